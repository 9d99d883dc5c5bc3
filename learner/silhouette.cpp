#include "learner/silhouette.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "base/error.h"
#include "learner/parallel.h"

namespace placekb::learner {

namespace {

constexpr size_t kParallelMin = 2'000;  // rows; each row costs n distance evaluations

// Sum of distances from (x, y) to the points xs[0..n), ys[0..n). Eight independent
// accumulators let the compiler keep the loop in SIMD registers (this file is built with
// -fno-math-errno so sqrt vectorises); the result is deterministic for a given n.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
double
distance_sum(const double* xs, const double* ys, size_t n, double x, double y) {
  constexpr size_t kLanes = 8;
  double acc[kLanes] = {};
  size_t j = 0;
  for (; j + kLanes <= n; j += kLanes) {
    for (size_t l = 0; l < kLanes; ++l) {
      double dx = xs[j + l] - x, dy = ys[j + l] - y;
      acc[l] += std::sqrt(dx * dx + dy * dy);
    }
  }
  double s = 0;
  for (; j < n; ++j) {
    double dx = xs[j] - x, dy = ys[j] - y;
    s += std::sqrt(dx * dx + dy * dy);
  }
  for (size_t l = 0; l < kLanes; ++l) s += acc[l];
  return s;
}

struct Grouped {
  std::vector<double> xs, ys;  // points ordered by cluster
  std::vector<size_t> begin;   // cluster c is [begin[c], begin[c+1])
  std::vector<int> label;      // cluster of each ordered point
};

Grouped group_by_label(const Points& X, std::span<const int> labels, std::span<const size_t> rows) {
  int k = 0;
  for (size_t r : rows) {
    if (labels[r] < 0) throw Error(Error::Kind::InvalidArgument, "negative silhouette label");
    k = std::max(k, labels[r] + 1);
  }
  std::vector<size_t> count(static_cast<size_t>(k) + 1, 0);
  for (size_t r : rows) ++count[static_cast<size_t>(labels[r]) + 1];
  Grouped g;
  g.begin.resize(count.size());
  std::partial_sum(count.begin(), count.end(), g.begin.begin());
  std::vector<size_t> pos(g.begin.begin(), g.begin.end() - 1);
  g.xs.resize(rows.size());
  g.ys.resize(rows.size());
  g.label.resize(rows.size());
  for (size_t r : rows) {
    size_t p = pos[static_cast<size_t>(labels[r])]++;
    g.xs[p] = X(static_cast<Eigen::Index>(r), 0);
    g.ys[p] = X(static_cast<Eigen::Index>(r), 1);
    g.label[p] = labels[r];
  }
  return g;
}

double sample_silhouette(const Grouped& g, size_t i) {
  const size_t k = g.begin.size() - 1, own = static_cast<size_t>(g.label[i]);
  const size_t n_own = g.begin[own + 1] - g.begin[own];
  if (n_own <= 1) return 0;
  double a = 0, b = std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < k; ++c) {
    size_t len = g.begin[c + 1] - g.begin[c];
    if (len == 0) continue;
    double s = distance_sum(&g.xs[g.begin[c]], &g.ys[g.begin[c]], len, g.xs[i], g.ys[i]);
    if (c == own)
      a = s / static_cast<double>(n_own - 1);
    else
      b = std::min(b, s / static_cast<double>(len));
  }
  double d = std::max(a, b);
  return d > 0 ? (b - a) / d : 0.0;
}

}  // namespace

double silhouette_score(const Points& X, std::span<const int> labels,
                        const SilhouetteOptions& opts) {
  const size_t n = static_cast<size_t>(X.rows());
  if (labels.size() != n)
    throw Error(Error::Kind::InvalidArgument, "silhouette: labels and points differ in number");
  std::vector<size_t> rows(n);
  std::iota(rows.begin(), rows.end(), size_t{0});
  if (opts.sample_size && *opts.sample_size < n) {
    std::mt19937_64 rng(opts.seed);
    for (size_t i = 0; i < *opts.sample_size; ++i) {  // partial Fisher-Yates
      size_t j = i + static_cast<size_t>(rng() % (n - i));
      std::swap(rows[i], rows[j]);
    }
    rows.resize(*opts.sample_size);
  }
  Grouped g = group_by_label(X, labels, rows);
  size_t distinct = 0;
  for (size_t c = 0; c + 1 < g.begin.size(); ++c) distinct += g.begin[c + 1] > g.begin[c];
  if (distinct < 2 || distinct > rows.size() - 1)
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("silhouette needs 2 <= clusters <= n - 1, got {} clusters for n = {}",
                            distinct, rows.size()));
  double part[2] = {0, 0};
  parallel_chunks(rows.size(), kParallelMin, [&](size_t b, size_t e, int chunk) {
    double s = 0;
    for (size_t i = b; i < e; ++i) s += sample_silhouette(g, i);
    part[chunk] = s;
  });
  return (part[0] + part[1]) / static_cast<double>(rows.size());
}

}  // namespace placekb::learner
