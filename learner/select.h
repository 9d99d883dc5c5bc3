// Choosing the number of mixture components (SPEC §4).
//  - silhouette (the thesis's rule): k in 2..min(max, n - 1) maximising the silhouette
//    score of the k-means labels (n_init restarts); ties go to the smaller k.
//  - bic: k in 1..min(max, n) minimising the BIC of a fitted mixture (each fit
//    initialised by one k-means run, as scikit-learn's GaussianMixture).
// With fewer than 3 points silhouette has no candidate and k = 1 is returned.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "learner/gmm.h"
#include "learner/kmeans.h"

namespace placekb::learner {

enum class Criterion { Silhouette, Bic };
const char* criterion_name(Criterion c);        // "silhouette" / "bic"
Criterion parse_criterion(std::string_view s);  // throws Error(InvalidArgument)

struct SelectOptions {
  Criterion criterion = Criterion::Silhouette;
  int max_components = 9;
  uint64_t seed = 0;
  int n_init = 10;  // k-means restarts for the silhouette labels
  GmmOptions gmm;   // for bic
};

struct Candidate {
  int k = 0;
  double value = 0;  // silhouette score or BIC
};

struct Selection {
  int k = 1;
  std::vector<Candidate> candidates;  // in increasing k
  std::optional<double> silhouette;   // of the chosen k's k-means labels (silhouette)
  std::vector<int> labels;            // k-means labels of the chosen k (silhouette)
  std::optional<GmmFit> fit;          // the chosen mixture (bic)
};

// REQUIRES: X.rows() >= 1, max_components >= 1.
Selection select_components(const Points& X, const SelectOptions& opts = {});

}  // namespace placekb::learner
