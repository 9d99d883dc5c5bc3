// The planar normal density. As scikit-learn's _estimate_log_gaussian_prob it goes
// through the upper-triangular Cholesky factor U of the precision (precision = U U^T, no
// covariance is inverted):
//   N(x; mu, Sigma) = det U / (2 pi) * exp(-|U^T (x - mu)|^2 / 2),
//   log(w N(x; mu, Sigma)) = ln w + ln det U - ln(2 pi) - |U^T (x - mu)|^2 / 2.
// The E-step (learner/gmm.cpp), the arrangement's held-out scores of a relative mixture
// (learner/relative_mixture.cpp), the costmap's coverage and density
// (learner/costmap.cpp), its grid (learner/grid.cpp: a per-row form of the same precision
// and offset) and held-out scoring (learner/evaluate.cpp) all start from PrecisionFactor
// below, in the log form or the plain one. (The arrangement's conditional costmap,
// learner/arrangement.cpp, still scores a placed object against the seats with its own
// closed form; docs/architecture.md lists it.) A covariance that is not positive definite
// has no density.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <span>

namespace placekb::learner {

// A weighted planar normal: a component of a fitted mixture (learner/gmm.h) and, with its
// orientation, of a stored model (learner/model.h).
struct Gaussian {
  double weight = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
};

// U = [[u00, u01], [0, u11]] with U U^T = Sigma^-1.
struct PrecisionFactor {
  double u00 = 1, u01 = 0, u11 = 1;
  // |U^T d|^2: the squared Mahalanobis length of d = (dx, dy).
  double sq_norm(double dx, double dy) const {
    const double y0 = u00 * dx, y1 = u01 * dx + u11 * dy;
    return y0 * y0 + y1 * y1;
  }
  Eigen::Matrix2d precision() const;  // U U^T
};

// U from the Cholesky factor L of cov (U = L^-T), in closed form: the arithmetic of
// Eigen's LLT and its triangular solve, to the bit. nullopt when cov is not positive
// definite (or not finite).
std::optional<PrecisionFactor> precision_factor(const Eigen::Matrix2d& cov);

// What one Gaussian's weighted log density needs, flattened for inner loops.
struct LogDensityTerm {
  double mx = 0, my = 0;  // the mean
  PrecisionFactor u;
  double offset = 0;  // ln w + ln det U - ln(2 pi)
  // log(w N(x, y)).
  double operator()(double x, double y) const { return offset - 0.5 * u.sq_norm(x - mx, y - my); }
};

// The term of w N(x; mean, cov); nullopt when cov is not positive definite.
std::optional<LogDensityTerm> log_density_term(const Eigen::Vector2d& mean,
                                               const Eigen::Matrix2d& cov, double weight = 1);
// The same for g, weighted by g.weight.
std::optional<LogDensityTerm> log_density_term(const Gaussian& g);

// N(x; g.mean, g.cov), without the weight (the plain form: no logarithms); 0 when g has no
// density.
double normal(const Gaussian& g, const Eigen::Vector2d& x);

// log sum_i exp(a_i), computed about the largest a_i so that nothing overflows; -inf for
// no terms (or only -inf ones). The log density of a mixture is that of its terms.
double log_sum_exp(std::span<const double> a);

}  // namespace placekb::learner
