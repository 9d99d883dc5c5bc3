#include "learner/vonmises.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace placekb::learner {

namespace {
constexpr double kMinR = 1e-300;  // keeps -2 ln R finite for a uniform spread
}

double bessel_ratio_a1(double kappa) {
  if (kappa <= 0) return 0;
  if (kappa < 500) return std::cyl_bessel_i(1.0, kappa) / std::cyl_bessel_i(0.0, kappa);
  // Asymptotic expansion (Abramowitz & Stegun 9.7.1), exact to ~1e-12 beyond 500 where
  // I0 and I1 overflow a double.
  double k = kappa;
  return 1 - 1 / (2 * k) - 1 / (8 * k * k) - 1 / (8 * k * k * k) - 25 / (128 * k * k * k * k);
}

double a1inv_approx(double r) {
  if (r < 0.53) return 2 * r + r * r * r + 5 * std::pow(r, 5) / 6;
  if (r < 0.85) return -0.4 + 1.39 * r + 0.43 / (1 - r);
  return 1 / (r * r * r - 4 * r * r + 3 * r);
}

double a1inv(double r) {
  if (r <= 0) return 0;
  if (r >= 1 - 1e-15) return kMaxKappa;
  double k = a1inv_approx(r);
  for (int it = 0; it < 50; ++it) {
    double a = bessel_ratio_a1(k);
    double da = 1 - a / k - a * a;  // d A1 / d kappa
    if (da <= 0) break;
    double next = std::max(k - (a - r) / da, k / 10);  // stay positive
    bool done = std::abs(next - k) <= 1e-13 * std::max(1.0, k);
    k = next;
    if (done) break;
  }
  return std::min(k, kMaxKappa);
}

namespace {

// The mean of cos and of sin.
std::pair<double, double> mean_resultant(std::span<const double> angles) {
  double c = 0, s = 0;
  for (double a : angles) {
    c += std::cos(a);
    s += std::sin(a);
  }
  c /= static_cast<double>(angles.size());
  s /= static_cast<double>(angles.size());
  return {c, s};
}

double direction(double c, double s) {
  const double mu = std::atan2(s, c);
  return mu <= -std::numbers::pi ? std::numbers::pi : mu;
}

}  // namespace

double circular_mean(std::span<const double> angles) {
  if (angles.empty()) return 0;
  const auto [c, s] = mean_resultant(angles);
  return direction(c, s);
}

VonMises fit_von_mises(std::span<const double> angles) {
  VonMises v;
  v.n = static_cast<int>(angles.size());
  if (angles.empty()) return v;
  const auto [c, s] = mean_resultant(angles);
  v.r = std::min(1.0, std::hypot(c, s));
  v.mu = direction(c, s);
  v.kappa = a1inv(v.r);
  v.var = -2 * std::log(std::max(v.r, kMinR));
  return v;
}

}  // namespace placekb::learner
