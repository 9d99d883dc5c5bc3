#include "learner/gmm.h"

#include <fmt/format.h>
#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "db/error.h"
#include "learner/parallel.h"

namespace placekb::learner {

namespace {

constexpr size_t kParallelMin = 50'000;
constexpr size_t kBlock = 256;  // samples per E-step block (fits L1 for k <= 9)
constexpr double kEps = std::numeric_limits<double>::epsilon();

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define PLACEKB_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define PLACEKB_SIMD_CLONES
#endif

// Responsibilities, component-major: column c holds every sample's responsibility for
// component c, so the M-step's sums are contiguous reductions. Not zero-initialised: the
// E-step writes every entry.
// The storage is a per-thread workspace kept between fits (it only grows): on VMs the
// first-touch page faults of a fresh n x k buffer cost about as much as an E-step.
struct Resp {
  size_t n = 0, k = 0;
  double* data = nullptr;
  Resp(size_t n_, size_t k_) : n(n_), k(k_), data(workspace(n_ * k_)) {}
  double* col(size_t c) { return data + c * n; }
  const double* col(size_t c) const { return data + c * n; }

 private:
  static double* workspace(size_t count) {
    thread_local std::unique_ptr<double[]> buf;
    thread_local size_t cap = 0;
    if (count > cap) {
      buf.reset();
      buf.reset(new double[count]);
      cap = count;
    }
    return buf.get();
  }
};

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

// exp(x) for x <= 0 to within 2 ulp, written so the compiler can vectorise it (glibc's exp
// is scalar). Cody-Waite reduction x = n ln2 + r, |r| <= ln2/2, then a degree-12 Taylor
// polynomial (truncation < 3e-17) and 2^n from the exponent bits. x below -708 is clamped:
// a responsibility of 1e-308 instead of 0 changes no sum.
inline double exp_nonpositive(double x) {
  constexpr double kLog2e = 1.4426950408889634, kLn2Hi = 6.93147180369123816490e-01,
                   kLn2Lo = 1.90821492927058770002e-10, kShifter = 6755399441055744.0;  // 1.5*2^52
  x = x < -708.0 ? -708.0 : x;
  double t = x * kLog2e + kShifter;  // round to nearest: n sits in t's low mantissa bits
  double n = t - kShifter;
  double r = (x - n * kLn2Hi) - n * kLn2Lo;
  double p = 1.0 / 479001600;
  p = p * r + 1.0 / 39916800;
  p = p * r + 1.0 / 3628800;
  p = p * r + 1.0 / 362880;
  p = p * r + 1.0 / 40320;
  p = p * r + 1.0 / 5040;
  p = p * r + 1.0 / 720;
  p = p * r + 1.0 / 120;
  p = p * r + 1.0 / 24;
  p = p * r + 1.0 / 6;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  int64_t bits = (std::bit_cast<int64_t>(t) + 1023) << 52;
  return p * std::bit_cast<double>(bits);
}

// One block of the E-step: lp (k x kBlock, component-major) receives the weighted log
// densities y = (x - mu)^T U of scikit-learn's _estimate_log_gaussian_prob, then is
// turned into responsibilities in place; lse receives each sample's log-sum-exp.
PLACEKB_SIMD_CLONES
void e_block(const double* xs, const double* ys, size_t m, const Term* t, size_t k, double* lp,
             double* mx, double* sum) {
  for (size_t c = 0; c < k; ++c) {
    const Term tc = t[c];
    double* l = lp + c * kBlock;
    for (size_t j = 0; j < m; ++j) {
      double dx = xs[j] - tc.mx, dy = ys[j] - tc.my;
      double y0 = tc.u00 * dx, y1 = tc.u01 * dx + tc.u11 * dy;
      l[j] = tc.offset - 0.5 * (y0 * y0 + y1 * y1);
    }
  }
  for (size_t j = 0; j < m; ++j) mx[j] = lp[j];
  for (size_t c = 1; c < k; ++c)
    for (size_t j = 0; j < m; ++j) mx[j] = std::max(mx[j], lp[c * kBlock + j]);
  for (size_t j = 0; j < m; ++j) sum[j] = 0;
  for (size_t c = 0; c < k; ++c) {
    double* l = lp + c * kBlock;
    for (size_t j = 0; j < m; ++j) {
      l[j] = exp_nonpositive(l[j] - mx[j]);
      sum[j] += l[j];
    }
  }
}

// Responsibility-weighted sums over [0, n): pass 0 gives sum w, sum w a, sum w b; pass 1
// gives sum w (a-ca)^2, sum w (a-ca)(b-cb), sum w (b-cb)^2. Eight lanes let the loop
// vectorise without reassociation flags; the order is fixed, so results are deterministic.
PLACEKB_SIMD_CLONES
void weighted_sums(int pass, const double* w, const double* a, const double* b, double ca,
                   double cb, size_t n, double out[3]) {
  constexpr size_t L = 8;
  double s0[L] = {}, s1[L] = {}, s2[L] = {};
  size_t i = 0;
  if (pass == 0) {
    for (; i + L <= n; i += L) {
      for (size_t l = 0; l < L; ++l) {
        double ww = w[i + l];
        s0[l] += ww;
        s1[l] += ww * a[i + l];
        s2[l] += ww * b[i + l];
      }
    }
    for (; i < n; ++i) s0[0] += w[i], s1[0] += w[i] * a[i], s2[0] += w[i] * b[i];
  } else {
    for (; i + L <= n; i += L) {
      for (size_t l = 0; l < L; ++l) {
        double ww = w[i + l], da = a[i + l] - ca, db = b[i + l] - cb;
        s0[l] += ww * da * da;
        s1[l] += ww * da * db;
        s2[l] += ww * db * db;
      }
    }
    for (; i < n; ++i) {
      double da = a[i] - ca, db = b[i] - cb;
      s0[0] += w[i] * da * da, s1[0] += w[i] * da * db, s2[0] += w[i] * db * db;
    }
  }
  out[0] = out[1] = out[2] = 0;
  for (size_t l = 0; l < L; ++l) out[0] += s0[l], out[1] += s1[l], out[2] += s2[l];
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

// scikit-learn's _estimate_gaussian_parameters for full covariances: nk = sum of
// responsibilities + 10 eps, means, covariances about the new means + reg_covar on the
// diagonal. Two passes over the data, each split over the threads.
std::vector<double> estimate_parameters(const Points& X, const Resp& resp, double reg_covar,
                                        GaussianMixture& m) {
  const size_t n = resp.n, kk = resp.k;
  const double *xs = X.col(0).data(), *ys = X.col(1).data();
  std::vector<std::array<double, 3>> acc(2 * kk);
  std::vector<double> nk(kk, 10 * kEps);
  m.components.assign(kk, Gaussian{});
  for (int pass = 0; pass < 2; ++pass) {
    int used = parallel_chunks(n, kParallelMin, [&](size_t b, size_t e, int chunk) {
      for (size_t c = 0; c < kk; ++c) {
        const Eigen::Vector2d& mu = m.components[c].mean;
        weighted_sums(pass, resp.col(c) + b, xs + b, ys + b, mu.x(), mu.y(), e - b,
                      acc[static_cast<size_t>(chunk) * kk + c].data());
      }
    });
    for (size_t c = 0; c < kk; ++c) {
      std::array<double, 3> s{0, 0, 0};
      for (int t = 0; t < used; ++t)
        for (int j = 0; j < 3; ++j) s[j] += acc[static_cast<size_t>(t) * kk + c][j];
      Gaussian& g = m.components[c];
      if (pass == 0) {
        nk[c] += s[0];
        g.mean = {s[1] / nk[c], s[2] / nk[c]};
      } else {
        g.cov << s[0] / nk[c] + reg_covar, s[1] / nk[c], s[1] / nk[c], s[2] / nk[c] + reg_covar;
      }
    }
  }
  return nk;
}

// _m_step: new parameters from the responsibilities; weights normalised by sum(nk).
void m_step(const Points& X, const Resp& resp, double reg_covar, GaussianMixture& m) {
  std::vector<double> nk = estimate_parameters(X, resp, reg_covar, m);
  double total = 0;
  for (double v : nk) total += v;
  for (size_t c = 0; c < nk.size(); ++c) {
    m.components[c].weight = nk[c] / total;
    set_precision(m.components[c]);
  }
}

// _initialize: labels as hard responsibilities, one M-step, weights divided by n. The
// hard responsibilities are summed straight from the labels (a one-hot matrix would only
// add zeros); the sums are the same as _estimate_gaussian_parameters' on that matrix.
GaussianMixture initialize(const Points& X, std::span<const int> labels, int k, double reg_covar) {
  const size_t kk = static_cast<size_t>(k);
  std::vector<double> nk(kk, 0), sx(kk, 0), sy(kk, 0), cxx(kk, 0), cxy(kk, 0), cyy(kk, 0);
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 0 || labels[i] >= k)
      throw Error(Error::Kind::InvalidArgument,
                  fmt::format("initial label {} is outside 0..{}", labels[i], k - 1));
    size_t c = static_cast<size_t>(labels[i]);
    nk[c] += 1;
    sx[c] += X(static_cast<Eigen::Index>(i), 0);
    sy[c] += X(static_cast<Eigen::Index>(i), 1);
  }
  GaussianMixture m;
  m.components.assign(kk, Gaussian{});
  for (size_t c = 0; c < kk; ++c) {
    nk[c] += 10 * kEps;
    m.components[c].mean = {sx[c] / nk[c], sy[c] / nk[c]};
  }
  for (size_t i = 0; i < labels.size(); ++i) {
    size_t c = static_cast<size_t>(labels[i]);
    double dx = X(static_cast<Eigen::Index>(i), 0) - m.components[c].mean.x();
    double dy = X(static_cast<Eigen::Index>(i), 1) - m.components[c].mean.y();
    cxx[c] += dx * dx;
    cxy[c] += dx * dy;
    cyy[c] += dy * dy;
  }
  for (size_t c = 0; c < kk; ++c) {
    Gaussian& g = m.components[c];
    g.cov << cxx[c] / nk[c] + reg_covar, cxy[c] / nk[c], cxy[c] / nk[c], cyy[c] / nk[c] + reg_covar;
    g.weight = nk[c] / static_cast<double>(X.rows());
    set_precision(g);
  }
  return m;
}

// _e_step: responsibilities into resp; returns the mean log-likelihood (log_prob_norm).
double e_step(const Points& X, const GaussianMixture& m, Resp& resp) {
  const size_t n = resp.n, kk = resp.k;
  const std::vector<Term> t = terms(m);
  const double *xs = X.col(0).data(), *ys = X.col(1).data();
  double part[2] = {0, 0};
  parallel_chunks(n, kParallelMin, [&](size_t b, size_t e, int chunk) {
    std::vector<double> lp(kk * kBlock), mx(kBlock), sum(kBlock);
    double s = 0;
    for (size_t b0 = b; b0 < e; b0 += kBlock) {
      const size_t len = std::min(kBlock, e - b0);
      e_block(xs + b0, ys + b0, len, t.data(), kk, lp.data(), mx.data(), sum.data());
      for (size_t j = 0; j < len; ++j) {
        s += mx[j] + std::log(sum[j]);
        sum[j] = 1.0 / sum[j];
      }
      for (size_t c = 0; c < kk; ++c) {
        double* out = resp.col(c) + b0;
        const double* l = lp.data() + c * kBlock;
        for (size_t j = 0; j < len; ++j) out[j] = l[j] * sum[j];
      }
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

std::vector<int> argmax_rows(const Resp& resp) {
  std::vector<int> labels(resp.n, 0);
  std::vector<double> best(resp.col(0), resp.col(0) + resp.n);
  for (size_t c = 1; c < resp.k; ++c) {
    const double* r = resp.col(c);
    for (size_t i = 0; i < resp.n; ++i) {
      if (r[i] > best[i]) {
        best[i] = r[i];
        labels[i] = static_cast<int>(c);
      }
    }
  }
  return labels;
}

}  // namespace

GmmFit fit_gmm(const Points& X, std::span<const int> init_labels, int k, const GmmOptions& opts) {
  check_input(X, k);
  if (init_labels.size() != static_cast<size_t>(X.rows()))
    throw Error(Error::Kind::InvalidArgument, "initial labels and points differ in number");
  Resp resp(static_cast<size_t>(X.rows()), static_cast<size_t>(k));
  GmmFit fit;
  fit.mixture = initialize(X, init_labels, k, opts.reg_covar);
  double lower_bound = -std::numeric_limits<double>::infinity();
  for (int it = 1; it <= opts.max_iter; ++it) {
    double prev = lower_bound;
    double log_prob_norm = e_step(X, fit.mixture, resp);
    m_step(X, resp, opts.reg_covar, fit.mixture);
    lower_bound = compute_lower_bound(log_prob_norm);
    fit.n_iter = it;
    if (std::abs(lower_bound - prev) < opts.tol) {
      fit.converged = true;
      break;
    }
  }
  fit.lower_bound = lower_bound;
  fit.mean_log_likelihood = e_step(X, fit.mixture, resp);
  fit.labels = argmax_rows(resp);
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
  Resp resp(static_cast<size_t>(X.rows()), m.components.size());
  return e_step(X, m, resp);
}

double log_density(const GaussianMixture& m, const Eigen::Vector2d& x) {
  Points one(1, 2);
  one.row(0) = x.transpose();
  return mean_log_likelihood(m, one);
}

std::vector<int> predict(const GaussianMixture& m, const Points& X) {
  Resp resp(static_cast<size_t>(X.rows()), m.components.size());
  e_step(X, m, resp);
  return argmax_rows(resp);
}

int gmm_parameter_count(int k) {
  return k * (2 + 3) + k - 1;
}

double bic(double mean_ll, size_t n, int k) {
  const double nn = static_cast<double>(n);
  return -2.0 * nn * mean_ll + gmm_parameter_count(k) * std::log(nn);
}

}  // namespace placekb::learner
