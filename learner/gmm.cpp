#include "learner/gmm.h"

#include <fmt/format.h>
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "db/error.h"
#include "learner/parallel.h"

namespace placekb::learner {

namespace {

constexpr size_t kParallelMin = 50'000;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// The per-component constants the E-step needs, flattened for the inner loop.
struct Term {
  double mx, my, u00, u01, u11, offset;  // offset = ln w + ln det U - ln(2 pi)
};

std::vector<Term> terms(const GaussianMixture& m) {
  std::vector<Term> t;
  t.reserve(m.components.size());
  for (const auto& g : m.components) {
    t.push_back({g.mean.x(), g.mean.y(), g.prec_chol(0, 0), g.prec_chol(0, 1), g.prec_chol(1, 1),
                 std::log(g.weight) + g.log_det_prec_chol - std::log(2 * std::numbers::pi)});
  }
  return t;
}

// Weighted log densities of point (x, y) into lp[0..k). y = (x - mu)^T U, as in
// scikit-learn's _estimate_log_gaussian_prob.
inline void weighted_log_prob(const std::vector<Term>& t, double x, double y, double* lp) {
  for (size_t c = 0; c < t.size(); ++c) {
    double dx = x - t[c].mx, dy = y - t[c].my;
    double y0 = t[c].u00 * dx, y1 = t[c].u01 * dx + t[c].u11 * dy;
    lp[c] = t[c].offset - 0.5 * (y0 * y0 + y1 * y1);
  }
}

// log-sum-exp of lp[0..k); also leaves exp(lp - lse) (the responsibilities) in resp.
inline double log_sum_exp(const double* lp, size_t k, double* resp) {
  double mx = *std::max_element(lp, lp + k);
  if (!std::isfinite(mx)) {
    std::fill(resp, resp + k, 1.0 / static_cast<double>(k));
    return mx;
  }
  double s = 0;
  for (size_t c = 0; c < k; ++c) s += (resp[c] = std::exp(lp[c] - mx));
  for (size_t c = 0; c < k; ++c) resp[c] /= s;
  return mx + std::log(s);
}

// Cholesky factor of the precision from a covariance, without forming an inverse:
// cov = L L^T, U = L^{-T} by triangular solve.
void set_precision(Gaussian& g) {
  Eigen::LLT<Eigen::Matrix2d> llt(g.cov);
  if (llt.info() != Eigen::Success)
    throw Error(Error::Kind::InvalidInput,
                "Gaussian mixture: a component has an ill-defined covariance "
                "(collapsed samples); try fewer components or a larger reg_covar");
  Eigen::Matrix2d linv = llt.matrixL().solve(Eigen::Matrix2d::Identity());
  g.prec_chol = linv.transpose();
  g.log_det_prec_chol = std::log(g.prec_chol(0, 0)) + std::log(g.prec_chol(1, 1));
}

// scikit-learn's _estimate_gaussian_parameters for full covariances: responsibilities
// (n x k, row-major) to nk, means and covariances. Two passes: covariances are taken
// about the new means.
std::vector<double> estimate_parameters(const Points& X, const std::vector<double>& resp, int k,
                                        double reg_covar, GaussianMixture& m) {
  const size_t n = static_cast<size_t>(X.rows()), kk = static_cast<size_t>(k);
  struct Acc {
    std::vector<double> nk, sx, sy, cxx, cxy, cyy;
  };
  std::vector<Acc> acc(2);
  int used = parallel_chunks(n, kParallelMin, [&](size_t b, size_t e, int chunk) {
    Acc& a = acc[static_cast<size_t>(chunk)];
    a.nk.assign(kk, 0);
    a.sx.assign(kk, 0);
    a.sy.assign(kk, 0);
    for (size_t i = b; i < e; ++i) {
      const double* r = &resp[i * kk];
      double x = X(static_cast<Eigen::Index>(i), 0), y = X(static_cast<Eigen::Index>(i), 1);
      for (size_t c = 0; c < kk; ++c) {
        a.nk[c] += r[c];
        a.sx[c] += r[c] * x;
        a.sy[c] += r[c] * y;
      }
    }
  });
  std::vector<double> nk(kk, 10 * kEps);
  m.components.assign(kk, Gaussian{});
  for (size_t c = 0; c < kk; ++c) {
    double sx = 0, sy = 0;
    for (int t = 0; t < used; ++t) {
      nk[c] += acc[static_cast<size_t>(t)].nk[c];
      sx += acc[static_cast<size_t>(t)].sx[c];
      sy += acc[static_cast<size_t>(t)].sy[c];
    }
    m.components[c].mean = {sx / nk[c], sy / nk[c]};
  }
  parallel_chunks(n, kParallelMin, [&](size_t b, size_t e, int chunk) {
    Acc& a = acc[static_cast<size_t>(chunk)];
    a.cxx.assign(kk, 0);
    a.cxy.assign(kk, 0);
    a.cyy.assign(kk, 0);
    for (size_t i = b; i < e; ++i) {
      const double* r = &resp[i * kk];
      double x = X(static_cast<Eigen::Index>(i), 0), y = X(static_cast<Eigen::Index>(i), 1);
      for (size_t c = 0; c < kk; ++c) {
        double dx = x - m.components[c].mean.x(), dy = y - m.components[c].mean.y();
        a.cxx[c] += r[c] * dx * dx;
        a.cxy[c] += r[c] * dx * dy;
        a.cyy[c] += r[c] * dy * dy;
      }
    }
  });
  for (size_t c = 0; c < kk; ++c) {
    double xx = 0, xy = 0, yy = 0;
    for (int t = 0; t < used; ++t) {
      xx += acc[static_cast<size_t>(t)].cxx[c];
      xy += acc[static_cast<size_t>(t)].cxy[c];
      yy += acc[static_cast<size_t>(t)].cyy[c];
    }
    Eigen::Matrix2d cov;
    cov << xx / nk[c] + reg_covar, xy / nk[c], xy / nk[c], yy / nk[c] + reg_covar;
    m.components[c].cov = cov;
  }
  return nk;
}

// _m_step: new parameters from the responsibilities; weights normalised by sum(nk).
void m_step(const Points& X, const std::vector<double>& resp, int k, double reg_covar,
            GaussianMixture& m) {
  std::vector<double> nk = estimate_parameters(X, resp, k, reg_covar, m);
  double total = 0;
  for (double v : nk) total += v;
  for (size_t c = 0; c < nk.size(); ++c) {
    m.components[c].weight = nk[c] / total;
    set_precision(m.components[c]);
  }
}

// _initialize: labels as hard responsibilities, one M-step, weights divided by n.
GaussianMixture initialize(const Points& X, std::span<const int> labels, int k, double reg_covar,
                           std::vector<double>& resp) {
  const size_t kk = static_cast<size_t>(k);
  std::fill(resp.begin(), resp.end(), 0.0);
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 0 || labels[i] >= k)
      throw Error(Error::Kind::InvalidArgument,
                  fmt::format("initial label {} is outside 0..{}", labels[i], k - 1));
    resp[i * kk + static_cast<size_t>(labels[i])] = 1.0;
  }
  GaussianMixture m;
  std::vector<double> nk = estimate_parameters(X, resp, k, reg_covar, m);
  for (size_t c = 0; c < kk; ++c) {
    m.components[c].weight = nk[c] / static_cast<double>(X.rows());
    set_precision(m.components[c]);
  }
  return m;
}

// _e_step: responsibilities into resp; returns the mean log-likelihood (log_prob_norm).
double e_step(const Points& X, const GaussianMixture& m, std::vector<double>& resp) {
  const size_t n = static_cast<size_t>(X.rows()), kk = m.components.size();
  const std::vector<Term> t = terms(m);
  double part[2] = {0, 0};
  parallel_chunks(n, kParallelMin, [&](size_t b, size_t e, int chunk) {
    std::vector<double> lp(kk);
    double s = 0;
    for (size_t i = b; i < e; ++i) {
      weighted_log_prob(t, X(static_cast<Eigen::Index>(i), 0), X(static_cast<Eigen::Index>(i), 1),
                        lp.data());
      s += log_sum_exp(lp.data(), kk, &resp[i * kk]);
    }
    part[chunk] = s;
  });
  return (part[0] + part[1]) / static_cast<double>(n);
}

// _compute_lower_bound: for GaussianMixture the mean log-likelihood itself.
double compute_lower_bound(double log_prob_norm) {
  return log_prob_norm;
}

void check_input(const Points& X, int k) {
  if (k < 1 || k > X.rows())
    throw Error(
        Error::Kind::InvalidArgument,
        fmt::format("a Gaussian mixture needs 1 <= k <= n, got k = {} for n = {}", k, X.rows()));
}

std::vector<int> argmax_rows(const std::vector<double>& resp, size_t n, size_t kk) {
  std::vector<int> labels(n);
  for (size_t i = 0; i < n; ++i) {
    const double* r = &resp[i * kk];
    labels[i] = static_cast<int>(std::max_element(r, r + kk) - r);
  }
  return labels;
}

}  // namespace

GmmFit fit_gmm(const Points& X, std::span<const int> init_labels, int k, const GmmOptions& opts) {
  check_input(X, k);
  if (init_labels.size() != static_cast<size_t>(X.rows()))
    throw Error(Error::Kind::InvalidArgument, "initial labels and points differ in number");
  const size_t n = static_cast<size_t>(X.rows()), kk = static_cast<size_t>(k);
  std::vector<double> resp(n * kk);
  GmmFit fit;
  fit.mixture = initialize(X, init_labels, k, opts.reg_covar, resp);
  double lower_bound = -std::numeric_limits<double>::infinity();
  for (int it = 1; it <= opts.max_iter; ++it) {
    double prev = lower_bound;
    double log_prob_norm = e_step(X, fit.mixture, resp);
    m_step(X, resp, k, opts.reg_covar, fit.mixture);
    lower_bound = compute_lower_bound(log_prob_norm);
    fit.n_iter = it;
    if (std::abs(lower_bound - prev) < opts.tol) {
      fit.converged = true;
      break;
    }
  }
  fit.lower_bound = lower_bound;
  fit.mean_log_likelihood = e_step(X, fit.mixture, resp);
  fit.labels = argmax_rows(resp, n, kk);
  return fit;
}

GmmFit fit_gmm(const Points& X, int k, const GmmOptions& opts) {
  check_input(X, k);
  KMeansOptions ko;
  ko.n_init = 1;
  ko.seed = opts.seed;
  KMeansResult km = kmeans(X, k, ko);
  return fit_gmm(X, km.labels, k, opts);
}

double mean_log_likelihood(const GaussianMixture& m, const Points& X) {
  std::vector<double> resp(static_cast<size_t>(X.rows()) * m.components.size());
  return e_step(X, m, resp);
}

double log_density(const GaussianMixture& m, const Eigen::Vector2d& x) {
  const std::vector<Term> t = terms(m);
  std::vector<double> lp(t.size()), resp(t.size());
  weighted_log_prob(t, x.x(), x.y(), lp.data());
  return log_sum_exp(lp.data(), t.size(), resp.data());
}

std::vector<int> predict(const GaussianMixture& m, const Points& X) {
  const size_t n = static_cast<size_t>(X.rows()), kk = m.components.size();
  std::vector<double> resp(n * kk);
  e_step(X, m, resp);
  return argmax_rows(resp, n, kk);
}

int gmm_parameter_count(int k) {
  return k * (2 + 3) + k - 1;
}

double bic(double mean_ll, size_t n, int k) {
  const double nn = static_cast<double>(n);
  return -2.0 * nn * mean_ll + gmm_parameter_count(k) * std::log(nn);
}

}  // namespace placekb::learner
