#include "learner/select.h"

#include <fmt/format.h>

#include <algorithm>

#include "base/error.h"
#include "learner/silhouette.h"

namespace placekb::learner {

const char* criterion_name(Criterion c) {
  return c == Criterion::Silhouette ? "silhouette" : "bic";
}

Criterion parse_criterion(std::string_view s) {
  if (s == "silhouette") return Criterion::Silhouette;
  if (s == "bic") return Criterion::Bic;
  throw Error(Error::Kind::InvalidArgument,
              fmt::format("criterion must be silhouette or bic, not '{}'", s));
}

namespace {

Selection by_silhouette(const Points& X, const SelectOptions& opts) {
  Selection sel;
  const int n = static_cast<int>(X.rows());
  const int hi = std::min(opts.max_components, n - 1);
  KMeansOptions ko;
  ko.n_init = opts.n_init;
  ko.seed = opts.seed;
  for (int k = 2; k <= hi; ++k) {
    KMeansResult km = kmeans(X, k, ko);
    // k-means on duplicated points can leave fewer distinct labels than k; such a k is
    // not a valid silhouette candidate.
    std::vector<char> seen(static_cast<size_t>(k), 0);
    int distinct = 0;
    for (int l : km.labels) distinct += !seen[static_cast<size_t>(l)]++;
    if (distinct < 2 || distinct > n - 1) continue;
    double s = silhouette_score(X, km.labels);
    sel.candidates.push_back({k, s});
    if (!sel.silhouette || s > *sel.silhouette) {
      sel.silhouette = s;
      sel.k = k;
      sel.labels = std::move(km.labels);
    }
  }
  return sel;
}

Selection by_bic(const Points& X, const SelectOptions& opts) {
  Selection sel;
  const int hi = std::min<int>(opts.max_components, static_cast<int>(X.rows()));
  GmmOptions go = opts.gmm;
  go.seed = opts.seed;
  double best = 0;
  for (int k = 1; k <= hi; ++k) {
    GmmFit fit;
    try {
      fit = fit_gmm(X, k, go);
    } catch (const Error&) {
      continue;  // a collapsed component: this k cannot be fitted
    }
    double b = bic(fit.mean_log_likelihood, static_cast<size_t>(X.rows()), k);
    sel.candidates.push_back({k, b});
    if (!sel.fit || b < best) {
      best = b;
      sel.k = k;
      sel.fit = std::move(fit);
    }
  }
  return sel;
}

}  // namespace

Selection select_components(const Points& X, const SelectOptions& opts) {
  if (X.rows() < 1 || opts.max_components < 1)
    throw Error(Error::Kind::InvalidArgument,
                "component selection needs at least one point and max_components >= 1");
  return opts.criterion == Criterion::Silhouette ? by_silhouette(X, opts) : by_bic(X, opts);
}

}  // namespace placekb::learner
