#include "learner/sampling.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "base/error.h"
#include "base/geometry.h"

namespace placekb::learner {

double Sampler::uniform() {
  for (;;) {
    const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    if (u > 0) return u;
  }
}

double Sampler::normal() {
  if (spare_) {
    spare_ = false;
    return spare_value_;
  }
  for (;;) {
    const double u = 2 * uniform() - 1, v = 2 * uniform() - 1;
    const double s = u * u + v * v;
    if (s >= 1 || s == 0) continue;
    const double f = std::sqrt(-2 * std::log(s) / s);
    spare_value_ = v * f;
    spare_ = true;
    return u * f;
  }
}

double Sampler::von_mises(double mu, double kappa) {
  constexpr double pi = std::numbers::pi;
  if (!(kappa > 1e-8)) return wrap_angle(pi * (2 * uniform() - 1));
  if (kappa > 1e7) return wrap_angle(mu + normal() / std::sqrt(kappa));
  // Best & Fisher (1979), Applied Statistics 28(2): 152-157.
  const double tau = 1 + std::sqrt(1 + 4 * kappa * kappa);
  const double rho = (tau - std::sqrt(2 * tau)) / (2 * kappa);
  const double r = (1 + rho * rho) / (2 * rho);
  double f;
  for (;;) {
    const double u1 = uniform(), u2 = uniform();
    const double z = std::cos(pi * u1);
    f = (1 + r * z) / (r + z);
    const double c = kappa * (r - f);
    if (c * (2 - c) - u2 > 0) break;
    if (std::log(c / u2) + 1 - c >= 0) break;
  }
  const double u3 = uniform();
  const double theta = std::acos(std::clamp(f, -1.0, 1.0));
  return wrap_angle(mu + (u3 > 0.5 ? theta : -theta));
}

size_t Sampler::pick(const std::vector<Component>& components) {
  double total = 0;
  for (const auto& c : components) total += std::max(c.weight, 0.0);
  if (components.empty() || !(total > 0))
    throw Error(Error::Kind::InvalidArgument, "cannot sample an empty costmap");
  double u = uniform() * total;
  size_t pick = components.size();
  for (size_t j = 0; j < components.size(); ++j) {
    if (!(components[j].weight > 0)) continue;
    pick = j;
    u -= components[j].weight;
    if (u < 0) break;
  }
  return pick;
}

Pose Sampler::draw(const Component& c, double spread) {
  // Cholesky L with L L^T = cov; a degenerate covariance contributes only its mean.
  Eigen::Matrix2d L = Eigen::Matrix2d::Zero();
  Eigen::LLT<Eigen::Matrix2d> llt(c.cov);
  if (llt.info() == Eigen::Success) L = spread * llt.matrixL().toDenseMatrix();
  const double z1 = normal(), z2 = normal();
  Pose p;
  p.x = c.mean.x() + L(0, 0) * z1;
  p.y = c.mean.y() + L(1, 0) * z1 + L(1, 1) * z2;
  p.yaw = von_mises(c.yaw_mu, c.yaw_kappa / (spread * spread));
  return p;
}

Pose Sampler::sample(const std::vector<Component>& components, double spread, size_t* picked) {
  check_spread(spread);
  const size_t j = pick(components);
  if (picked) *picked = j;
  return draw(components[j], spread);
}

std::vector<Pose> Sampler::sample(const std::vector<Component>& components, size_t n,
                                  double spread) {
  std::vector<Pose> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(sample(components, spread));
  return out;
}

void check_spread(double spread) {
  if (!(spread > 0 && spread <= 1))
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("spread must be in (0, 1], not {}", spread));
}

std::vector<Pose> sample_poses(const std::vector<Component>& components, size_t n, uint64_t seed,
                               double spread) {
  Sampler s(seed);
  return s.sample(components, n, spread);
}

}  // namespace placekb::learner
