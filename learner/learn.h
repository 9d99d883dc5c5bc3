// Model building (SPEC §4): one model per (key, type, role) from the complete placements
// of the store, persisted with a fingerprint of its input so that `learn` refits only what
// changed. learn() is what writes models, model_components and model_relations (through
// learner/model.h).
//
// Per (key, type) with at least min_samples complete placements:
//  - storage: the from-poses, always in the map frame (storage surfaces are drawers and
//    shelves, not the table); destination: the to-poses (map frame, or with frame
//    "surface" the poses in the planar frame of the model's most frequent surface, only
//    rows on that surface: the pose stored at extraction or import, else computed from
//    the surface's pose in the `surfaces` table, so `surface set` after `import-csv`
//    works; rows whose surface pose is unknown are left out and counted);
//  - positions: a full-covariance Gaussian mixture by EM; destination k chosen by the
//    criterion, storage k = storage_components (1) unless that is 0 (then the criterion);
//  - orientation: per component a von Mises of the yaws assigned (max posterior) to it;
//  - symbolic location: storage = the most frequent storage surface of the type in the
//    kitchen, destination = the most frequent destination surface for the full key; ties
//    by name;
//  - components are ordered by mean (x, then y); weights are kept.
// Relations: for each key and ordered pair of distinct destination types (A, B), each
// component i of A relates to the component j of B with the nearest mean.
// The fingerprint hashes the model's sorted input rows, its symbolic location and the
// options; an unchanged fingerprint reuses the stored model. Models whose (key, type,
// role) no longer qualifies would be deleted: only with `replace` (SPEC §11: nothing is
// deleted unasked); without it learn throws Error(Conflict) naming them and changes
// nothing. Refitting a model from changed input is not a replacement. Models are fitted
// first and then written in one transaction.
#pragma once

#include <functional>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/placements.h"
#include "db/store.h"
#include "learner/model.h"
#include "learner/outside.h"
#include "learner/select.h"

namespace placekb::learner {

struct LearnOptions {
  Criterion criterion = Criterion::Silhouette;
  int max_components = 9;
  int min_samples = 10;
  uint64_t seed = 0;
  std::string frame = "map";   // "map" or "surface"
  int storage_components = 1;  // 0: choose by the criterion as for destinations
  bool arrangement = true;     // also fit the arrangement model (learner/arrangement.h)
  bool force = false;          // refit even when the fingerprint is unchanged
  bool replace = false;        // remove the models that no longer qualify (else refuse)
  // Learn from placements outside their surface's stored extent too (learner/outside.h);
  // by default they are left out and named in the report.
  bool include_outside = false;
  // Called after fitting, before the write lock is taken (each attempt): where a test
  // commits from another connection to see that learn fits again.
  std::function<void()> after_fit;
};

// A model by its identity, with the usable placements it has now (below min_samples).
struct ModelRef {
  Key key;
  std::string type;
  Role role = Role::Destination;
  int n = 0;
};

struct ModelSummary {
  Key key;
  std::string type;
  Role role = Role::Destination;
  int n = 0, k = 0;
  std::optional<double> score, bic, log_likelihood;
  std::optional<std::string> symbolic_location;
  std::vector<double> weights;  // by component index
  bool refit = false;           // false: reused unchanged
};

struct LearnReport {
  std::vector<ModelSummary> models;  // by key, type, role
  int refit = 0, reused = 0, removed = 0;
  size_t relations = 0;
  // Why the rest was not learned (the `learn` summary):
  db::PlacementCounts placements;        // all rows; incomplete ones are never learned from
  std::vector<ModelRef> skipped;         // 1..min_samples-1 usable placements, no model
  std::vector<ModelRef> removed_models;  // with replace: the models removed
  // frame "surface": destination rows left out because their surface's pose is unknown.
  struct UnknownSurface {
    std::string kitchen, surface;
    int rows = 0;
  };
  std::vector<UnknownSurface> unknown_surfaces;
  // Placement ends outside their surface's stored extent (left out unless
  // include_outside); outside_checked is false when no surface is stored, so nothing was
  // checked.
  std::vector<OutsidePlacement> outside;
  bool outside_checked = false;
  int arrangements = -1;  // keys whose arrangement was fitted; -1: not refitted
  int attempts = 1;       // fits: more than 1 when placements changed during a fit
};

// Learns from the placements rows as they are: a caller whose episodes may lack their
// rows (ingested without extraction) calls reasoner::refresh_placements first, as `placekb
// learn` does. Throws Error(InvalidArgument) for bad options, Error(Conflict) when models
// would be removed without opts.replace, Error(Permission/Database) when the store cannot
// be written.
LearnReport learn(const db::Store& store, const LearnOptions& opts = {});

// A fitted (not yet persisted) model from points and yaws; exposed for tests and benches.
// criterion "fixed" with k = fixed_k when fixed_k > 0.
Model fit_model(const Points& X, std::span<const double> yaws, const LearnOptions& opts,
                int fixed_k);

// Relations of one key from its destination models (see above).
std::vector<Relation> compute_relations(const Key& key, const std::vector<Model>& destination);

}  // namespace placekb::learner
