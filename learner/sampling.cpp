#include "learner/sampling.h"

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

Pose Sampler::sample(const std::vector<Component>& components) {
  double total = 0;
  for (const auto& c : components) total += std::max(c.weight, 0.0);
  if (components.empty() || !(total > 0))
    throw Error(Error::Kind::InvalidArgument, "cannot sample an empty costmap");
  double u = uniform() * total;
  const Component* pick = nullptr;
  for (const auto& c : components) {
    if (!(c.weight > 0)) continue;
    pick = &c;
    u -= c.weight;
    if (u < 0) break;
  }
  // Cholesky L with L L^T = cov; a degenerate covariance contributes only its mean.
  Eigen::Matrix2d L = Eigen::Matrix2d::Zero();
  Eigen::LLT<Eigen::Matrix2d> llt(pick->cov);
  if (llt.info() == Eigen::Success) L = llt.matrixL();
  const double z1 = normal(), z2 = normal();
  Pose p;
  p.x = pick->mean.x() + L(0, 0) * z1;
  p.y = pick->mean.y() + L(1, 0) * z1 + L(1, 1) * z2;
  p.yaw = von_mises(pick->yaw_mu, pick->yaw_kappa);
  return p;
}

std::vector<Pose> Sampler::sample(const std::vector<Component>& components, size_t n) {
  std::vector<Pose> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(sample(components));
  return out;
}

std::vector<Pose> sample_poses(const std::vector<Component>& components, size_t n, uint64_t seed) {
  Sampler s(seed);
  return s.sample(components, n);
}

}  // namespace placekb::learner
