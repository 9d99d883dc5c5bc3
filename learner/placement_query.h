// The placement query (SPEC §5, §8): one request and one answer for both models, so that
// the Prolog layer, the CLI, the ROS node, evaluate and the pictures ask the same question
// the same way and each output form is one converter of the answer.
//
// Which model answers is decided here and nowhere else (choose_model):
// - a storage query: the thesis model (the arrangement models destinations only), whatever
//   was asked for;
// - model Thesis: the thesis model; model Arrangement: the arrangement model (NotFound
//   when the key has no arrangement or the type no model in it);
// - model Default: the arrangement model once it is learned for the key and has a model of
//   the type, else the thesis model.
//
// Weights: Learned keeps the model's weights renormalised over the returned components;
// Uniform gives each returned component 1/n, under either model (SPEC §11).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/geometry.h"
#include "db/store.h"
#include "learner/arrangement.h"
#include "learner/costmap.h"
#include "learner/footprint.h"
#include "learner/grid.h"
#include "learner/model.h"
#include "learner/sampling.h"

namespace placekb::learner {

enum class ModelChoice { Default, Thesis, Arrangement };
// "default" (also "auto"), "thesis", "arrangement"; else Error(InvalidArgument).
ModelChoice parse_model_choice(std::string_view s);

enum class AnsweringModel { Thesis, Arrangement };
const char* model_name(AnsweringModel m);  // "thesis" / "arrangement"

struct PlacedInput {
  std::string type;  // a VR type or an alias, as the caller names it
  double x = 0, y = 0;
  std::optional<double> yaw;  // the thesis model ignores it
};

struct PlacementRequest {
  std::string type;  // a VR type or an alias
  Key key;
  Role role = Role::Destination;
  std::vector<PlacedInput> placed;
  ModelChoice model = ModelChoice::Default;
  Weights weights = Weights::Learned;
};

struct PlacementAnswer {
  AnsweringModel model = AnsweringModel::Thesis;
  std::string type;           // the resolved VR type
  TypeResolution resolution;  // how the queried name became `type`
  Key key;
  Role role = Role::Destination;
  // Thesis: "cut", "relation", "empty" (rule_name); arrangement: "started",
  // "empty seats", "table", "full".
  std::string rule;
  // The anchor type: the thesis rule "relation"'s; the arrangement's when every component
  // follows the same placed type; else "".
  std::string anchor;
  // Map frame, in index order; weights as the request's `weights` says.
  std::vector<Component> components;
  // Arrangement only, per component: its seat (-1 at table level) and the placed type it
  // follows ("" for the seat's own model). Empty for the thesis model.
  std::vector<int> seat_of;
  std::vector<std::string> anchor_of;
  // The placed objects that the model used (names resolved to VR types; ignored ones left
  // out) and what each covers: the thesis model's covered component index, the
  // arrangement's seat (-1: none or table level). `footprint` is the store's, for pictures.
  struct Placed {
    std::string type;
    double x = 0, y = 0;
    std::optional<double> yaw;
    int covers = -1;
    Footprint footprint;
  };
  std::vector<Placed> placed;
  std::vector<PlacedInput> ignored;  // as the caller named them, in request order
  // Arrangement only: the new object's own footprint and every placed object's (the
  // keep-out that sampling avoids and that masks the grid).
  bool has_keepout = false;
  Footprint footprint;
  std::vector<Keepout> keepout;
  std::optional<std::string> surface;  // the destination (or storage) surface
  std::optional<Box> surface_box;      // its extent, where known (clips the grid)
};

// The answer of a thesis costmap as it stands (for callers holding a learner::Costmap):
// its placed objects without yaw and footprint, no ignored objects (the costmap keeps
// their names only).
PlacementAnswer thesis_answer(const Costmap& cm);

// The grid of an answer (SPEC §5): the thesis model's full mixture sum, the arrangement
// model's with negligible tails cut (kArrangementNegligible) and its cells masked by the
// keep-out (mask_grid). An empty answer gives 0 x 0 cells. Error(InvalidArgument) as
// make_grid.
Grid make_grid(const PlacementAnswer& a, double resolution = kDefaultResolution);

// One pose from the answer, its deviations scaled by spread (SPEC §5, Sampler): the
// arrangement's avoid the keep-out (sample_avoiding; nullopt when no try found room), the
// thesis's are plain draws. nullopt for no components.
std::optional<Pose> sample_pose(const PlacementAnswer& a, Sampler& sampler, double spread = 1.0);

// Owns both engines of one store (each caches per store and revalidates through the
// store's change stamp). Not thread-safe: one per store per thread.
class PlacementEngine {
 public:
  explicit PlacementEngine(const db::Store& store);
  PlacementEngine(const PlacementEngine&) = delete;
  PlacementEngine& operator=(const PlacementEngine&) = delete;

  // Error(NotFound) when the type is unknown or the chosen model has none of it.
  PlacementAnswer query(const PlacementRequest& r);
  // The model query() would answer with (the rule at the top of this file).
  AnsweringModel choose_model(const PlacementRequest& r);

  Key resolve_key(const KeyFilter& filter) { return thesis_.resolve_key(filter); }
  CostmapEngine& thesis() { return thesis_; }
  ArrangementEngine& arrangement() { return arrangement_; }
  const db::Store& store() const { return store_; }

 private:
  PlacementAnswer query_thesis(const PlacementRequest& r);
  PlacementAnswer query_arrangement(const PlacementRequest& r);

  const db::Store& store_;
  CostmapEngine thesis_;
  ArrangementEngine arrangement_;
};

}  // namespace placekb::learner
