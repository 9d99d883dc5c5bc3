// k-means on planar points, with scikit-learn's KMeans semantics (algorithm="lloyd"):
// k-means++ seeding with 2 + floor(ln k) local trials, Lloyd iterations until the total
// squared centre shift is at most tol * mean(per-axis variance), n_init restarts keeping
// the lowest inertia. The random stream is our own std::mt19937_64, so results are
// deterministic for a seed but not bit-identical to scikit-learn's.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace placekb::learner {

using Points = Eigen::MatrixX2d;  // one point per row; columns are x and y (contiguous)

struct KMeansOptions {
  int n_init = 10;  // scikit-learn 1.2's default
  int max_iter = 300;
  double tol = 1e-4;  // relative to the mean per-axis variance of the data
  uint64_t seed = 0;
};

struct KMeansResult {
  Eigen::MatrixX2d centers;  // k x 2
  std::vector<int> labels;   // 0..k-1 per point
  double inertia = 0;        // sum of squared distances to the assigned centre
  int n_iter = 0;            // Lloyd iterations of the kept run
};

// REQUIRES: 1 <= k <= X.rows(). Throws Error(InvalidArgument) otherwise.
KMeansResult kmeans(const Points& X, int k, const KMeansOptions& opts = {});

// k-means++ seeding alone (exposed for tests): k distinct-by-construction centres drawn
// from the rows of X.
Eigen::MatrixX2d kmeans_plusplus(const Points& X, int k, uint64_t seed);

}  // namespace placekb::learner
