#include "learner/gaussian.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace placekb::learner {

Eigen::Matrix2d PrecisionFactor::precision() const {
  Eigen::Matrix2d p;
  p << u00 * u00 + u01 * u01, u01 * u11, u01 * u11, u11 * u11;
  return p;
}

std::optional<PrecisionFactor> precision_factor(const Eigen::Matrix2d& cov) {
  // cov = L L^T with L = [[l00, 0], [l10, l11]], read from the lower triangle.
  const double a = cov(0, 0);
  if (!(a > 0)) return std::nullopt;
  const double l00 = std::sqrt(a);
  const double l10 = cov(1, 0) / l00;
  const double rest = cov(1, 1) - l10 * l10;
  if (!(rest > 0)) return std::nullopt;
  const double l11 = std::sqrt(rest);
  // L^-1 column by column, as the triangular solve does: reciprocal pivots, then the
  // off-diagonal entry eliminated and scaled.
  const double i00 = 1.0 / l00, i11 = 1.0 / l11;
  const PrecisionFactor u{i00, (-(i00 * l10)) * i11, i11};
  if (!std::isfinite(u.u00) || !std::isfinite(u.u01) || !std::isfinite(u.u11)) return std::nullopt;
  return u;
}

std::optional<LogDensityTerm> log_density_term(const Eigen::Vector2d& mean,
                                               const Eigen::Matrix2d& cov, double weight) {
  const auto u = precision_factor(cov);
  if (!u) return std::nullopt;
  const double log_det = std::log(u->u00) + std::log(u->u11);
  return LogDensityTerm{mean.x(), mean.y(), *u,
                        std::log(weight) + log_det - std::log(2 * std::numbers::pi)};
}

std::optional<LogDensityTerm> log_density_term(const Gaussian& g) {
  return log_density_term(g.mean, g.cov, g.weight);
}

double normal(const Gaussian& g, const Eigen::Vector2d& x) {
  // The same density as exp of the log form, through the determinant instead of the
  // factor: one square root and one division where the factor takes two of each, which
  // matters for costmap_value/4, called once per point. Positive definite exactly when
  // precision_factor() has a factor: a > 0 and det > 0.
  const double a = g.cov(0, 0), b = g.cov(1, 0), c = g.cov(1, 1);
  const double det = a * c - b * b;
  if (!(a > 0) || !(det > 0) || !std::isfinite(det)) return 0;
  const double dx = x.x() - g.mean.x(), dy = x.y() - g.mean.y();
  const double q = (c * dx * dx - 2 * b * dx * dy + a * dy * dy) / det;
  constexpr double kInv2Pi = 0.5 * std::numbers::inv_pi;
  return kInv2Pi / std::sqrt(det) * std::exp(-0.5 * q);
}

double log_sum_exp(std::span<const double> a) {
  const double best =
      a.empty() ? -std::numeric_limits<double>::infinity() : *std::max_element(a.begin(), a.end());
  if (!(best > -std::numeric_limits<double>::infinity())) return best;
  double sum = 0;
  for (double v : a) sum += std::exp(v - best);
  return best + std::log(sum);
}

}  // namespace placekb::learner
