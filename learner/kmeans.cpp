#include "learner/kmeans.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "base/error.h"
#include "learner/parallel.h"

namespace placekb::learner {

namespace {

constexpr size_t kParallelMin = 50'000;

double sq_dist(const Points& X, Eigen::Index i, double cx, double cy) {
  double dx = X(i, 0) - cx, dy = X(i, 1) - cy;
  return dx * dx + dy * dy;
}

// Uniform in [0, 1) from the 53 high bits, independent of libstdc++'s distributions.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// scikit-learn's tolerance: tol times the mean of the per-axis variances.
double scaled_tol(const Points& X, double tol) {
  if (X.rows() == 0) return 0;
  Eigen::RowVector2d mean = X.colwise().mean();
  double var =
      (X.rowwise() - mean).array().square().colwise().sum().sum() / static_cast<double>(X.rows());
  return tol * var / 2.0;
}

struct Partial {
  std::vector<double> sx, sy;
  std::vector<int64_t> count;
  int64_t changed = 0;
  double inertia = 0;
};

// Buffers reused by every restart and iteration of one kmeans() call. The thesis data
// fit hundreds of k-means runs on 10-100 points each, where allocating these per
// iteration cost more than the arithmetic.
struct Workspace {
  std::vector<double> closest, cumsum;
  Partial parts[2];
};

Eigen::MatrixX2d seed_centers(const Points& X, int k, std::mt19937_64& rng, Workspace& ws) {
  const Eigen::Index n = X.rows();
  Eigen::MatrixX2d centers(k, 2);
  Eigen::Index first = static_cast<Eigen::Index>(rng() % static_cast<uint64_t>(n));
  centers.row(0) = X.row(first);
  std::vector<double>& closest = ws.closest;
  std::vector<double>& cumsum = ws.cumsum;
  closest.resize(static_cast<size_t>(n));
  cumsum.resize(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) closest[i] = sq_dist(X, i, centers(0, 0), centers(0, 1));
  const int trials = 2 + static_cast<int>(std::log(static_cast<double>(k)));
  for (int c = 1; c < k; ++c) {
    std::partial_sum(closest.begin(), closest.end(), cumsum.begin());
    const double pot = cumsum.back();
    double best_pot = std::numeric_limits<double>::infinity();
    Eigen::Index best = 0;
    for (int t = 0; t < trials; ++t) {
      double r = uniform01(rng) * pot;
      auto it = std::lower_bound(cumsum.begin(), cumsum.end(), r);
      Eigen::Index cand = std::min<Eigen::Index>(it - cumsum.begin(), n - 1);
      double cx = X(cand, 0), cy = X(cand, 1), p = 0;
      for (Eigen::Index i = 0; i < n; ++i) p += std::min(closest[i], sq_dist(X, i, cx, cy));
      if (p < best_pot) {
        best_pot = p;
        best = cand;
      }
    }
    centers.row(c) = X.row(best);
    for (Eigen::Index i = 0; i < n; ++i)
      closest[i] = std::min(closest[i], sq_dist(X, i, centers(c, 0), centers(c, 1)));
  }
  return centers;
}

// One fused pass: assigns every point to its nearest centre (ties to the lower index) and
// accumulates the per-centre sums for the next centres. Returns how many labels changed.
int64_t assign(const Points& X, const Eigen::MatrixX2d& centers, std::vector<int>& labels,
               Eigen::MatrixX2d* sums, std::vector<int64_t>* counts, double* inertia,
               Workspace& ws) {
  const int k = static_cast<int>(centers.rows());
  Partial* parts = ws.parts;
  int used = parallel_chunks(static_cast<size_t>(X.rows()), kParallelMin,
                             [&](size_t b, size_t e, int chunk) {
                               Partial& p = parts[static_cast<size_t>(chunk)];
                               p.sx.assign(k, 0);
                               p.sy.assign(k, 0);
                               p.count.assign(k, 0);
                               p.changed = 0;
                               p.inertia = 0;
                               for (size_t i = b; i < e; ++i) {
                                 auto ii = static_cast<Eigen::Index>(i);
                                 int best = 0;
                                 double bd = sq_dist(X, ii, centers(0, 0), centers(0, 1));
                                 for (int c = 1; c < k; ++c) {
                                   double d = sq_dist(X, ii, centers(c, 0), centers(c, 1));
                                   if (d < bd) {
                                     bd = d;
                                     best = c;
                                   }
                                 }
                                 if (labels[i] != best) ++p.changed;
                                 labels[i] = best;
                                 p.sx[best] += X(ii, 0);
                                 p.sy[best] += X(ii, 1);
                                 ++p.count[best];
                                 p.inertia += bd;
                               }
                             });
  int64_t changed = 0;
  if (sums) sums->setZero(k, 2);
  if (counts) counts->assign(k, 0);
  if (inertia) *inertia = 0;
  for (int t = 0; t < used; ++t) {
    const Partial& p = parts[static_cast<size_t>(t)];
    changed += p.changed;
    if (inertia) *inertia += p.inertia;
    for (int c = 0; c < k; ++c) {
      if (sums) {
        (*sums)(c, 0) += p.sx[c];
        (*sums)(c, 1) += p.sy[c];
      }
      if (counts) (*counts)[c] += p.count[c];
    }
  }
  return changed;
}

// An empty cluster takes the point farthest from its centre (scikit-learn relocates empty
// clusters the same way), so a run always ends with k non-empty clusters when n >= k.
void relocate_empty(const Points& X, const Eigen::MatrixX2d& old_centers,
                    const std::vector<int>& labels, Eigen::MatrixX2d& centers,
                    std::vector<int64_t>& counts) {
  std::vector<Eigen::Index> taken;
  for (int c = 0; c < centers.rows(); ++c) {
    if (counts[c] > 0) continue;
    double far = -1;
    Eigen::Index pick = 0;
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      if (std::find(taken.begin(), taken.end(), i) != taken.end()) continue;
      int l = labels[static_cast<size_t>(i)];
      double d = sq_dist(X, i, old_centers(l, 0), old_centers(l, 1));
      if (d > far) {
        far = d;
        pick = i;
      }
    }
    taken.push_back(pick);
    centers.row(c) = X.row(pick);
    counts[c] = 1;
  }
}

KMeansResult lloyd(const Points& X, Eigen::MatrixX2d centers, const KMeansOptions& opts, double tol,
                   Workspace& ws) {
  const int k = static_cast<int>(centers.rows());
  KMeansResult r;
  r.labels.assign(static_cast<size_t>(X.rows()), -1);
  Eigen::MatrixX2d sums;
  std::vector<int64_t> counts;
  for (int it = 0; it < opts.max_iter; ++it) {
    int64_t changed = assign(X, centers, r.labels, &sums, &counts, nullptr, ws);
    r.n_iter = it + 1;
    if (changed == 0) {  // labels stable: the centres are already their means
      break;
    }
    Eigen::MatrixX2d next = centers;
    for (int c = 0; c < k; ++c) {
      if (counts[c] > 0) next.row(c) = sums.row(c) / static_cast<double>(counts[c]);
    }
    relocate_empty(X, centers, r.labels, next, counts);
    double shift = (next - centers).squaredNorm();
    centers = next;
    if (shift <= tol) break;
  }
  // Labels (and inertia) with respect to the final centres, as scikit-learn reports them.
  assign(X, centers, r.labels, nullptr, nullptr, &r.inertia, ws);
  r.centers = centers;
  return r;
}

void check_k(const Points& X, int k) {
  if (k < 1 || k > X.rows())
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("k-means needs 1 <= k <= n, got k = {} for n = {}", k, X.rows()));
}

}  // namespace

Eigen::MatrixX2d kmeans_plusplus(const Points& X, int k, uint64_t seed) {
  check_k(X, k);
  std::mt19937_64 rng(seed);
  Workspace ws;
  return seed_centers(X, k, rng, ws);
}

KMeansResult kmeans(const Points& X, int k, const KMeansOptions& opts) {
  check_k(X, k);
  const double tol = scaled_tol(X, opts.tol);
  std::mt19937_64 rng(opts.seed);
  KMeansResult best;
  best.inertia = std::numeric_limits<double>::infinity();
  Workspace ws;
  for (int run = 0; run < std::max(1, opts.n_init); ++run) {
    KMeansResult r = lloyd(X, seed_centers(X, k, rng, ws), opts, tol, ws);
    if (r.inertia < best.inertia) best = std::move(r);
  }
  return best;
}

}  // namespace placekb::learner
