// Numbers instead of pictures: how well the learned placement models predict
// held-out demonstrations, and how a table-setting planner that uses them fares.
//
// (a) Held-out fit. The complete placements of one key are split into folds:
//     - by episode (leave-one-episode-out) when every placement comes from an episode;
//     - otherwise (CSV imports carry no episodes) K folds by rows: the rows in
//       list_placements order are shuffled with a seeded Fisher-Yates (mt19937_64) and
//       row i of the shuffle goes to fold i mod K.
//     For each fold and destination type, the model is refitted in memory on the other
//     folds with the learner's own fit_model (nothing is written to the store), once
//     with silhouette and once with BIC selection, and the fold's placements of that type
//     on the type's destination surface (the symbolic location over all the data) are
//     scored: log of the mixture density (learned weights) at the placement's position.
//     A type whose training part has fewer than min_samples placements is not scored in
//     that fold. The baseline is a uniform density over the table: -ln(area of B), where
//     B is the surface's box (the `surfaces` row) grown to contain every scored point, or,
//     without a surfaces row, the bounding box of the scored points on that surface.
// (b) Table-setting simulation: `runs` runs of plan_table with the thesis model (the
//     logic of examples/set_table.pl) for `seats` seats, run r seeded with seed + r, measuring:
//     - the share of sampled poses whose position lies inside the table box (the
//       costmap's surface box, else the box of (a));
//     - the share of spoons that lie within `spoon_tolerance` to the right of a bowl at
//       the same seat: each bowl and spoon belongs to its nearest seat; the spoon counts
//       when some bowl of its seat has d = spoon - bowl with |d| <= tolerance and
//       d . right > |d . forward|, i.e. within 45 degrees of the seat's right;
//       "right" of a seat facing phi is (sin phi, -cos phi);
//     - pairwise overlaps between the placed objects' footprints (a per-type size table,
//       learner/footprint.h), as the mean number of overlapping pairs per run and the
//       share of runs with at least one.
//     Seats come from the caller (the generator's ground truth) or else from the bowl's
//     destination components: each mean is a seat, facing the table across its nearest
//     table edge.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "db/store.h"
#include "learner/arrangement.h"
#include "learner/costmap.h"
#include "learner/footprint.h"
#include "learner/learn.h"
#include "learner/placement_query.h"
#include "learner/sampling.h"

namespace placekb::learner {

// ---- the planner -----------------------------------------------------------------

struct PlannedObject {
  int round = 0;        // 0-based seat round of the planner
  std::string name;     // as requested (an alias such as "spoon")
  std::string type;     // the resolved VR type ("" when the type has no model)
  bool placed = false;  // false: empty costmap, no model, or no room left; nothing sampled
  std::string rule;     // the answer's rule (PlacementAnswer::rule), "" without an answer
  Pose pose;
  bool arrangement = false;  // answered by the arrangement model
};

// The set_table logic of examples/set_table.pl: for round 0..seats-1 and each object name
// in order, query the destination costmap of the name under `model` given every object
// placed so far (by its requested name, with its sampled yaw), draw one pose from the
// answer with `sampler` and `spread` (learner::sample_pose, as costmap_sample/3's
// spread(F): the arrangement's avoid the keep-out) and place it. An empty costmap, an
// unknown type or a draw that finds no room leaves the object unplaced and the planner
// goes on. evaluate runs it with model Thesis and spread 1 (the thesis's simulation) and
// Default with EvalOptions::spread (as set_table.pl runs: the arrangement where it has a
// model of the name, else the thesis model).
std::vector<PlannedObject> plan_table(PlacementEngine& engine, const Key& key, int seats,
                                      const std::vector<std::string>& objects, Sampler& sampler,
                                      ModelChoice model, double spread);

// ---- evaluation ------------------------------------------------------------------

struct SeatTruth {
  std::string name;
  double x = 0, y = 0, facing = 0;  // facing: yaw from the person into the table
};

struct EvalOptions {
  KeyFilter key;
  int runs = 100;
  int seats = 4;
  uint64_t seed = 0;
  int folds = 10;  // K of the K-fold split for placements without episodes
  int max_components = 9;
  int min_samples = 10;
  std::vector<std::string> objects = {"bowl", "spoon", "cup"};  // per seat, in order
  std::string bowl = "bowl", spoon = "spoon";                   // names in `objects`
  double spoon_tolerance = 0.15;                                // m
  std::optional<std::vector<SeatTruth>> seats_truth;            // else from the bowl model
  FootprintTable footprints = default_footprints();
  bool fit = true, simulate = true;  // which parts to run
  bool arrangement = true;           // also score and simulate the arrangement model
  int max_seat_rounds = 6;           // the arrangement simulation runs 1..this many seats
  // The arrangement simulation's sampling spread (SPEC §5), examples/set_table.pl's
  // default: at 1 (the costmap's own density) 79 % of the CSV's spoons land within 5 cm
  // of the thesis-relation target at 4 seats and 82 % of the 6-seat layout's objects at
  // 6; at 0.4 99 % and 97 % (docs/evaluate.md).
  double spread = 0.4;
};

struct FitScore {
  int scored = 0;  // held-out placements scored
  double arrangement = 0, arrangement_median = 0, arrangement_wins = 0;  // model(arrangement)
  double uniform = 0;                            // mean held-out log-likelihood of the baseline
  double silhouette = 0, bic = 0;                // ... of the refitted models
  double silhouette_median = 0, bic_median = 0;  // median held-out log-likelihood
  double silhouette_wins = 0, bic_wins = 0;      // % of placements scored above uniform
  double silhouette_k = 0, bic_k = 0;            // mean number of components over the folds
};

struct FitReport {
  std::string method;  // "leave-one-episode-out" or "k-fold"
  int folds = 0;
  std::map<std::string, FitScore> types;          // by VR type
  FitScore overall;                               // over every scored placement
  std::map<std::string, Box> boxes;               // the baseline's box per surface
  std::map<std::string, std::string> box_source;  // "surfaces" or "placements"
  int unscored = 0;  // held-out placements of types too rare in their training part
};

struct SimReport {
  int runs = 0, seats = 0;
  std::vector<std::string> objects;
  std::string seats_source;  // "ground truth" or "bowl components"
  std::vector<SeatTruth> seat_list;
  Box table;
  int requested = 0, placed = 0, on_table = 0;
  int spoons = 0, spoons_right = 0;
  int overlap_pairs = 0, runs_with_overlap = 0;
  std::map<std::string, int> overlaps_by_pair;  // "A/B" (sorted names) -> count
  double on_table_pct() const { return placed ? 100.0 * on_table / placed : 0; }
  double spoon_pct() const { return spoons ? 100.0 * spoons_right / spoons : 0; }
  double overlaps_per_run() const { return runs ? double(overlap_pairs) / runs : 0; }
  double overlap_run_pct() const { return runs ? 100.0 * runs_with_overlap / runs : 0; }
};

// The arrangement model's simulation for one seat count: plan_table runs with the
// default model.
// Relative-correct: each object after the first at a round is judged against the first
// (the bowl) of its round, in the frame facing into the table across the edge nearest
// that bowl: on a CSV store (no episodes) only the spoon, against the offset the thesis
// relation pairs with it (the covering bowl component's related spoon component, mean
// minus mean); with episodes every object, against the modes of the offsets the
// demonstrations show (same episode, nearest first-object), within `tolerance` and, for
// boxes, 20 degrees of the mode's relative yaw. Where the target itself would overlap the
// bowl, the nearest pose that does not.
struct ArrangementSim {
  int seats = 0, runs = 0;
  int requested = 0, placed = 0;
  int overlap_pairs = 0, runs_with_overlap = 0;
  int judged = 0, correct = 0;
  std::map<std::string, std::pair<int, int>> by_object;  // name -> (correct, judged)
  double placed_pct() const { return requested ? 100.0 * placed / requested : 0; }
  double correct_pct() const { return judged ? 100.0 * correct / judged : 0; }
};

struct ArrangementReport {
  int learned_seats = 0;
  double spread = 1;                 // the planner's sampling spread
  std::string target;                // "thesis relation (CSV)" or "demonstrated offsets (episodes)"
  std::vector<ArrangementSim> sims;  // seats 1..max_seat_rounds
};

struct EvalReport {
  Key key;
  std::optional<FitReport> fit;
  std::optional<SimReport> sim;
  std::optional<ArrangementReport> arrangement;
};

// Runs (a) and/or (b) on the store's placements and models. (b) needs learned models
// (placekb learn); (a) does not. Error(NotFound) when the key resolves to nothing,
// Error(InvalidArgument) for bad options. Reads only.
EvalReport evaluate(const db::Store& store, const EvalOptions& opts = {});

}  // namespace placekb::learner
