// Planar Gaussian mixtures with full covariances, fitted by EM with scikit-learn's
// GaussianMixture semantics (covariance_type="full", n_init=1, init_params="kmeans"):
//  - _initialize: hard responsibilities from k-means labels, then one M-step (weights
//    divided by n);
//  - _e_step: log-sum-exp over the weighted log densities of learner/gaussian.h (through
//    the Cholesky factor of each precision, no explicit inverse);
//  - _m_step: nk = sum of responsibilities + 10 eps, means, covariances with reg_covar on
//    the diagonal, weights nk / sum(nk);
//  - _compute_lower_bound: the mean per-sample log-likelihood of the E-step; EM stops
//    when it changes by less than tol, or after max_iter iterations;
//  - a final E-step gives labels consistent with the fitted parameters.
// Large inputs (>= 50k points) run the E- and M-steps on two threads.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <vector>

#include "learner/gaussian.h"
#include "learner/kmeans.h"

namespace placekb::learner {

struct GmmOptions {
  double reg_covar = 1e-6;
  double tol = 1e-3;
  int max_iter = 100;
  uint64_t seed = 0;  // for the k-means initialisation when no labels are given
  // Every covariance eigenvalue is raised to at least this (m^2) after each M-step: the
  // arrangement model's floors (SPEC §8), which keep a component of a few coincident
  // placements from collapsing. 0 (scikit-learn's behaviour) leaves reg_covar alone.
  double var_floor = 0;
  // Fits the weights alone: means and covariances stay those of the start, each weight
  // is (sum of its responsibilities + its starting weight) / (n + 1), so a sparse type
  // takes a borrowed shape (the arrangement model's class shapes).
  bool weights_only = false;
  // The final E-step that sets labels and mean_log_likelihood. Model selection's many small
  // fits use neither (they score held-out points), and it is one pass in seven there.
  bool final_pass = true;
};

struct GaussianMixture {
  std::vector<Gaussian> components;
  int k() const { return static_cast<int>(components.size()); }
};

struct GmmFit {
  GaussianMixture mixture;
  double mean_log_likelihood = 0;  // under the final parameters (scikit-learn's score(X))
  double lower_bound = 0;          // the last iteration's value (lower_bound_)
  int n_iter = 0;
  bool converged = false;
  std::vector<int> labels;  // argmax responsibility under the final parameters (final_pass)
};

// Fits k components, initialised from one k-means run (n_init = 1, opts.seed), exactly as
// scikit-learn's GaussianMixture does. REQUIRES 1 <= k <= X.rows().
GmmFit fit_gmm(const Points& X, int k, const GmmOptions& opts = {});
// Fits from given labels in 0..k-1 (e.g. the k-means solution model selection kept).
GmmFit fit_gmm(const Points& X, std::span<const int> init_labels, int k,
               const GmmOptions& opts = {});

// EM from the given parameters (a warm start, e.g. the fit of a larger floor, or a shape
// whose weights alone are fitted with opts.weights_only). REQUIRES 1 <= start.k().
GmmFit fit_gmm(const Points& X, const GaussianMixture& start, const GmmOptions& opts = {});

// Weighted EM from the given parameters: point i counts weights[i] times (finite, >= 0,
// not all 0), in the responsibilities' sums and in the mean log-likelihood. The
// arrangement model's seat assignment runs EM over each placement in every seat's frame,
// weighted by how probably it belongs to that seat.
GmmFit fit_gmm(const Points& X, const GaussianMixture& start, std::span<const double> weights,
               const GmmOptions& opts = {});

// log p(x_i) of each point (scikit-learn's score_samples).
std::vector<double> score_samples(const GaussianMixture& m, const Points& X);

// Raises every eigenvalue of cov to at least var_floor (the symmetric part of cov).
Eigen::Matrix2d floor_covariance(const Eigen::Matrix2d& cov, double var_floor);

// Mean per-sample log-likelihood of X under m.
double mean_log_likelihood(const GaussianMixture& m, const Points& X);
// Log density of one point.
double log_density(const GaussianMixture& m, const Eigen::Vector2d& x);
// Component of maximum posterior for each point.
std::vector<int> predict(const GaussianMixture& m, const Points& X);

// Free parameters of a full-covariance planar mixture: k*(2 + 3) + k - 1.
int gmm_parameter_count(int k);
// Bayesian information criterion, as scikit-learn's bic(X): -2 n mean_ll + p ln n.
double bic(double mean_log_likelihood, size_t n, int k);

}  // namespace placekb::learner
