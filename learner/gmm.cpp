#include "learner/gmm.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>

#include "base/error.h"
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

// The per-component constants the E-step needs (learner/gaussian.h), one per component.
void terms(const GaussianMixture& m, std::vector<LogDensityTerm>& t) {
  t.clear();
  for (const auto& g : m.components) {
    auto term = log_density_term(g);
    if (!term)
      throw Error(Error::Kind::InvalidInput,
                  "Gaussian mixture: a component has an ill-defined covariance "
                  "(collapsed samples); try fewer components or a larger reg_covar");
    t.push_back(*term);
  }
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
// densities (LogDensityTerm, scikit-learn's _estimate_log_gaussian_prob plus ln w), then
// is turned in place into exp(lp - mx), the unnormalised responsibilities; mx receives
// each sample's largest weighted log density and sum the sum of its exp(lp - mx), so the
// sample's log-sum-exp is mx + ln sum.
PLACEKB_SIMD_CLONES
void e_block(const double* xs, const double* ys, size_t m, const LogDensityTerm* t, size_t k,
             double* lp, double* mx, double* sum) {
  for (size_t c = 0; c < k; ++c) {
    const LogDensityTerm tc = t[c];
    double* l = lp + c * kBlock;
    for (size_t j = 0; j < m; ++j) l[j] = tc(xs[j], ys[j]);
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

// Responsibility-weighted moments of one block about a shift (cx, cy): sum w, sum w dx,
// sum w dy, sum w dx^2, sum w dx dy, sum w dy^2 with d = x - c and w = l * inv (the
// block's unnormalised densities times 1 / their sample sums). Eight lanes let the loop
// vectorise without reassociation flags; the order is fixed, so results are
// deterministic.
PLACEKB_SIMD_CLONES
void block_moments(const double* l, const double* inv, const double* xs, const double* ys,
                   double cx, double cy, size_t m, double out[6]) {
  constexpr size_t L = 8;
  double s[6][L] = {};
  size_t j = 0;
  for (; j + L <= m; j += L) {
    for (size_t q = 0; q < L; ++q) {
      double w = l[j + q] * inv[j + q], dx = xs[j + q] - cx, dy = ys[j + q] - cy;
      double wx = w * dx, wy = w * dy;
      s[0][q] += w;
      s[1][q] += wx;
      s[2][q] += wy;
      s[3][q] += wx * dx;
      s[4][q] += wx * dy;
      s[5][q] += wy * dy;
    }
  }
  for (; j < m; ++j) {
    double w = l[j] * inv[j], dx = xs[j] - cx, dy = ys[j] - cy;
    s[0][0] += w, s[1][0] += w * dx, s[2][0] += w * dy;
    s[3][0] += w * dx * dx, s[4][0] += w * dx * dy, s[5][0] += w * dy * dy;
  }
  for (int t = 0; t < 6; ++t) {
    double v = 0;
    for (size_t q = 0; q < L; ++q) v += s[t][q];
    out[t] += v;
  }
}

// One E-step's sufficient statistics for component c, about the shift c = the
// component's current mean (see block_moments).
using Moments = std::array<double, 6>;

// scikit-learn's _m_step (_estimate_gaussian_parameters for full covariances, then
// weights normalised by sum(nk)) from the moments: nk = sum r + 10 eps, means =
// sum r x / nk, covariances about the new means + reg_covar on the diagonal. With
// S1 = sum r (x - c), S2 = sum r (x - c)(x - c)^T and d = mean - c, the centred sum is
// S2 - d S1^T - S1 d^T + (sum r) d d^T exactly; c is the previous mean, so d is small
// and nothing cancels. This lets one pass over the data serve both steps.
// With opts.weights_only, only the weights move: prior (the starting weights) acts as
// one pseudo-observation spread over the components.
void m_step(const std::vector<Moments>& mom, const GmmOptions& opts,
            const std::vector<double>& prior, GaussianMixture& m) {
  const double reg_covar = opts.reg_covar;
  const size_t kk = mom.size();
  if (opts.weights_only) {
    double n = 0;
    for (const Moments& t : mom) n += t[0];
    for (size_t c = 0; c < kk; ++c) m.components[c].weight = (mom[c][0] + prior[c]) / (n + 1.0);
    return;
  }
  std::vector<double> nk(kk);
  double total = 0;
  for (size_t c = 0; c < kk; ++c) {
    const Moments& t = mom[c];
    Gaussian& g = m.components[c];
    nk[c] = t[0] + 10 * kEps;
    const double cx = g.mean.x(), cy = g.mean.y();
    const double mx = (t[1] + cx * t[0]) / nk[c], my = (t[2] + cy * t[0]) / nk[c];
    const double dx = mx - cx, dy = my - cy;
    const double sxx = t[3] - 2 * dx * t[1] + t[0] * dx * dx;
    const double sxy = t[4] - dx * t[2] - dy * t[1] + t[0] * dx * dy;
    const double syy = t[5] - 2 * dy * t[2] + t[0] * dy * dy;
    g.mean = {mx, my};
    g.cov << sxx / nk[c] + reg_covar, sxy / nk[c], sxy / nk[c], syy / nk[c] + reg_covar;
    if (opts.var_floor > 0) g.cov = floor_covariance(g.cov, opts.var_floor);
    total += nk[c];
  }
  for (size_t c = 0; c < kk; ++c) m.components[c].weight = nk[c] / total;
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
  }
  return m;
}

// _e_step, fused with what the next M-step and the final prediction need: returns the
// mean log-likelihood (log_prob_norm) and, when asked, each component's moments about
// its current mean (mom) and each sample's component of maximum posterior (labels). The
// n x k responsibility matrix is never stored: each block's responsibilities are used
// while they sit in L1.
// With sample weights sw, each sample counts sw[i] times (its responsibilities are scaled
// by it and the mean is weighted); row_ll, when given, receives each sample's log density.
double e_pass(const Points& X, const GaussianMixture& m, std::vector<Moments>* mom,
              std::vector<int>* labels, const double* sw = nullptr, double* row_ll = nullptr) {
  const size_t n = static_cast<size_t>(X.rows()), kk = m.components.size();
  // The calling thread's buffers, reused across passes (named here, so a helper thread of
  // parallel_chunks writes the caller's, not its own).
  thread_local std::vector<LogDensityTerm> t_buf;
  thread_local std::vector<Moments> acc_buf[2];
  std::vector<LogDensityTerm>& t = t_buf;
  std::vector<Moments>* acc = acc_buf;
  acc[0].clear();  // a chunk this pass does not run must add nothing below
  acc[1].clear();
  terms(m, t);
  const double *xs = X.col(0).data(), *ys = X.col(1).data();
  if (labels) labels->assign(n, 0);
  double part[2] = {0, 0};
  parallel_chunks(n, kParallelMin, [&](size_t b, size_t e, int chunk) {
    // Per-thread scratch, grown and never zeroed: every entry is written before it is
    // read, and the small fits of model selection (thousands of passes over a few dozen
    // points) would otherwise spend more on allocating and clearing it than on the data.
    thread_local std::vector<double> scratch;
    if (scratch.size() < (kk + 2) * kBlock) scratch.resize((kk + 2) * kBlock);
    double* lp_ = scratch.data();
    struct {
      double* p;
      double* data() const { return p; }
      double& operator[](size_t i) const { return p[i]; }
    } lp{lp_}, mx{lp_ + kk * kBlock}, sum{lp_ + (kk + 1) * kBlock};
    std::vector<Moments>& a = acc[chunk];
    a.assign(kk, Moments{});
    double s = 0;
    for (size_t b0 = b; b0 < e; b0 += kBlock) {
      const size_t len = std::min(kBlock, e - b0);
      e_block(xs + b0, ys + b0, len, t.data(), kk, lp.data(), mx.data(), sum.data());
      for (size_t j = 0; j < len; ++j) {
        const double ll = mx[j] + std::log(sum[j]);
        const double wj = sw ? sw[b0 + j] : 1.0;
        if (row_ll) row_ll[b0 + j] = ll;
        s += sw ? (wj > 0 ? wj * ll : 0.0) : ll;
        sum[j] = wj / sum[j];
      }
      if (mom) {
        for (size_t c = 0; c < kk; ++c)
          block_moments(lp.data() + c * kBlock, sum.data(), xs + b0, ys + b0, t[c].mx, t[c].my, len,
                        a[c].data());
      }
      if (labels) {
        // The first maximum, as numpy's argmax over the responsibilities.
        for (size_t j = 0; j < len; ++j) {
          int best = 0;
          for (size_t c = 1; c < kk; ++c)
            if (lp[c * kBlock + j] > lp[static_cast<size_t>(best) * kBlock + j])
              best = static_cast<int>(c);
          (*labels)[b0 + j] = best;
        }
      }
    }
    part[chunk] = s;
  });
  if (mom) {
    mom->assign(kk, Moments{});
    for (int chunk = 0; chunk < 2; ++chunk)
      for (size_t c = 0; c < acc[chunk].size(); ++c)
        for (int q = 0; q < 6; ++q) (*mom)[c][q] += acc[chunk][c][q];
  }
  double total = static_cast<double>(n);
  if (sw) {
    total = 0;
    for (size_t i = 0; i < n; ++i) total += sw[i];
  }
  return (part[0] + part[1]) / total;
}

// _compute_lower_bound: for GaussianMixture the mean log-likelihood itself.
double compute_lower_bound(double log_prob_norm) {
  return log_prob_norm;
}

GmmFit run_em(const Points& X, GmmFit fit, const GmmOptions& opts, const double* sw = nullptr);

void check_input(const Points& X, int k) {
  if (k < 1 || k > X.rows())
    throw Error(
        Error::Kind::InvalidArgument,
        fmt::format("a Gaussian mixture needs 1 <= k <= n, got k = {} for n = {}", k, X.rows()));
}

}  // namespace

GmmFit fit_gmm(const Points& X, std::span<const int> init_labels, int k, const GmmOptions& opts) {
  check_input(X, k);
  if (init_labels.size() != static_cast<size_t>(X.rows()))
    throw Error(Error::Kind::InvalidArgument, "initial labels and points differ in number");
  GmmFit fit;
  fit.mixture = initialize(X, init_labels, k, opts.reg_covar);
  if (opts.var_floor > 0)
    for (auto& g : fit.mixture.components) g.cov = floor_covariance(g.cov, opts.var_floor);
  return run_em(X, std::move(fit), opts);
}

GmmFit fit_gmm(const Points& X, const GaussianMixture& start, const GmmOptions& opts) {
  if (start.components.empty() || X.rows() < 1)
    throw Error(Error::Kind::InvalidArgument, "a warm-started mixture needs components and points");
  GmmFit fit;
  fit.mixture = start;
  return run_em(X, std::move(fit), opts);
}

namespace {

// The EM loop of every fit: E-step, M-step, the lower bound's change against tol.
GmmFit run_em(const Points& X, GmmFit fit, const GmmOptions& opts, const double* sw) {
  std::vector<double> prior;
  for (const auto& g : fit.mixture.components) prior.push_back(g.weight);
  std::vector<Moments> mom;
  double lower_bound = -std::numeric_limits<double>::infinity();
  for (int it = 1; it <= opts.max_iter; ++it) {
    double prev = lower_bound;
    double log_prob_norm = e_pass(X, fit.mixture, &mom, nullptr, sw);
    m_step(mom, opts, prior, fit.mixture);
    lower_bound = compute_lower_bound(log_prob_norm);
    fit.n_iter = it;
    if (std::abs(lower_bound - prev) < opts.tol) {
      fit.converged = true;
      break;
    }
  }
  fit.lower_bound = lower_bound;
  if (opts.final_pass) fit.mean_log_likelihood = e_pass(X, fit.mixture, nullptr, &fit.labels, sw);
  return fit;
}

}  // namespace

GmmFit fit_gmm(const Points& X, const GaussianMixture& start, std::span<const double> weights,
               const GmmOptions& opts) {
  if (start.components.empty() || weights.size() != static_cast<size_t>(X.rows()))
    throw Error(Error::Kind::InvalidArgument,
                "a weighted mixture needs components and one weight per point");
  double total = 0;
  for (double w : weights) {
    if (!(w >= 0) || !std::isfinite(w))
      throw Error(Error::Kind::InvalidArgument, "sample weights must be finite and >= 0");
    total += w;
  }
  if (!(total > 0)) throw Error(Error::Kind::InvalidArgument, "sample weights are all 0");
  GmmFit fit;
  fit.mixture = start;
  return run_em(X, std::move(fit), opts, weights.data());
}

std::vector<double> score_samples(const GaussianMixture& m, const Points& X) {
  std::vector<double> out(static_cast<size_t>(X.rows()));
  e_pass(X, m, nullptr, nullptr, nullptr, out.data());
  return out;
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
  return e_pass(X, m, nullptr, nullptr);
}

double log_density(const GaussianMixture& m, const Eigen::Vector2d& x) {
  Points one(1, 2);
  one.row(0) = x.transpose();
  return mean_log_likelihood(m, one);
}

std::vector<int> predict(const GaussianMixture& m, const Points& X) {
  std::vector<int> labels;
  e_pass(X, m, nullptr, &labels);
  return labels;
}

Eigen::Matrix2d floor_covariance(const Eigen::Matrix2d& cov, double var_floor) {
  // Closed-form eigen-decomposition of the symmetric 2x2 matrix: the floors run in every
  // M-step of the arrangement fit, where a general solver would cost more than the step.
  const double a = cov(0, 0), d = cov(1, 1), b = 0.5 * (cov(0, 1) + cov(1, 0));
  const double half_tr = 0.5 * (a + d), disc = std::hypot(0.5 * (a - d), b);
  const double l1 = half_tr + disc, l2 = half_tr - disc;  // l1 >= l2
  if (l2 >= var_floor) {
    Eigen::Matrix2d s;
    s << a, b, b, d;
    return s;
  }
  const double f1 = std::max(l1, var_floor), f2 = var_floor;
  // Unit eigenvector of l1: (b, l1 - a) or (l1 - d, b), whichever is better conditioned.
  double vx = b, vy = l1 - a;
  if (std::abs(l1 - d) > std::abs(vy)) vx = l1 - d, vy = b;
  const double nv = std::hypot(vx, vy);
  if (nv == 0) {  // b == 0 and a == d: a multiple of the identity
    Eigen::Matrix2d s;
    s << std::max(a, var_floor), 0, 0, std::max(d, var_floor);
    return s;
  }
  vx /= nv, vy /= nv;
  Eigen::Matrix2d s;
  s << f1 * vx * vx + f2 * vy * vy, (f1 - f2) * vx * vy, (f1 - f2) * vx * vy,
      f1 * vy * vy + f2 * vx * vx;
  return s;
}

int gmm_parameter_count(int k) {
  return k * (2 + 3) + k - 1;
}

double bic(double mean_ll, size_t n, int k) {
  const double nn = static_cast<double>(n);
  return -2.0 * nn * mean_ll + gmm_parameter_count(k) * std::log(nn);
}

}  // namespace placekb::learner
