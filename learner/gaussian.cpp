#include "learner/gaussian.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace placekb::learner {

Eigen::Matrix2d LogDensityTerm::precision() const {
  Eigen::Matrix2d p;
  p << u00 * u00 + u01 * u01, u01 * u11, u01 * u11, u11 * u11;
  return p;
}

std::optional<LogDensityTerm> log_density_term(const Eigen::Vector2d& mean,
                                               const Eigen::Matrix2d& cov, double weight) {
  Eigen::LLT<Eigen::Matrix2d> llt(cov);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix2d linv = llt.matrixL().solve(Eigen::Matrix2d::Identity());
  const Eigen::Matrix2d u = linv.transpose();
  const double log_det = std::log(u(0, 0)) + std::log(u(1, 1));
  if (!std::isfinite(log_det) || !u.allFinite()) return std::nullopt;
  return LogDensityTerm{mean.x(), mean.y(),
                        u(0, 0),  u(0, 1),
                        u(1, 1),  std::log(weight) + log_det - std::log(2 * std::numbers::pi)};
}

std::optional<LogDensityTerm> log_density_term(const Gaussian& g) {
  return log_density_term(g.mean, g.cov, g.weight);
}

double log_normal(const Gaussian& g, const Eigen::Vector2d& x) {
  const auto t = log_density_term(g.mean, g.cov);
  return t ? (*t)(x.x(), x.y()) : -std::numeric_limits<double>::infinity();
}

double normal(const Gaussian& g, const Eigen::Vector2d& x) {
  return std::exp(log_normal(g, x));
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
