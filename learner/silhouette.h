// The silhouette score (Rousseeuw 1987) with scikit-learn's silhouette_score semantics:
// Euclidean distances; a(i) = mean distance to the other members of i's cluster,
// b(i) = the smallest mean distance to another cluster, s(i) = (b - a) / max(a, b),
// s(i) = 0 for a point alone in its cluster (and for a = b = 0); the score is the mean.
// Exact O(n^2): points are grouped by cluster so each (point, cluster) sum is one
// contiguous, vectorised reduction; rows are split over two threads for large n.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "learner/kmeans.h"

namespace placekb::learner {

struct SilhouetteOptions {
  // Score a random subset of this many points (as silhouette_score's sample_size); the
  // subset is drawn without replacement with seed. nullopt: every point.
  std::optional<size_t> sample_size;
  uint64_t seed = 0;
};

// REQUIRES: labels in 0..; 2 <= distinct labels <= n - 1 (as scikit-learn); throws
// Error(InvalidArgument) otherwise.
double silhouette_score(const Points& X, std::span<const int> labels,
                        const SilhouetteOptions& opts = {});

}  // namespace placekb::learner
