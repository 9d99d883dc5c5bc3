// Placement queries (SPEC §5): which components of a type's learned model are left for
// the next object, given the objects already placed. This replaces the thesis's
// GetCostmap and GetSymbolicLocation services.
//
// The algorithm, for the queried type o under a key and role:
// - A placed object *covers* the component of its own type's model (same key, same role)
//   with the highest posterior at its position: argmax_i w_i N(x; mu_i, Sigma_i), using
//   the learned weights whatever `weights` says; ties go to the lower index.
// 1. Nothing placed, or every placed object of type o: o's components minus those
//    covered by placed objects of type o (the *cut* costmap).
// 2. Else the anchor types p != o among the placed types, ordered by the mean `distance`
//    of the relation rows p -> o (a type without such rows comes last), ties by name.
//    For each placed object of type p, the component it covers relates to a component j
//    of o; j is free when no placed o covers it. The free j's of the first anchor type
//    that has any are the answer.
// 3. No anchor yields a free component: the cut costmap of step 1.
// 4. Nothing left: an empty costmap, not an error.
// The answer depends only on the multiset of placed objects, not their order.
//
// Weights: Learned renormalises the learned weights over the returned components;
// Uniform gives each returned component 1/n (the thesis evaluation).
//
// Type names may be aliases (db/aliases.h):
// - the queried name resolves to the VR types that have a model under the key and role;
//   among several the one fitted on the most placements wins, ties by name (SPOON on
//   the thesis data is SpoonSoup: 53 placements against SpoonDessert's 18);
// - a placed name that resolves to o (among others) is of type o; otherwise to the
//   resolved type that has a model, preferring one with relations to o, then the most
//   placements, then the name.
// - A placed object whose name resolves to no type with a model (a tray nobody
//   learned) is ignored: it covers nothing and is no anchor. It is listed in
//   Costmap::ignored so that callers can warn.
//
// Frames: a model learned in a surface's frame (`learn --frame surface`) is answered in
// the map frame where that surface stands now (its `surfaces` row, db/surfaces.h): placed positions
// are taken into the surface's frame to find what they cover, and the returned components (mean,
// covariance, yaw) are rotated and translated back. Error(NotFound) when that surface's pose is
// unknown.
#pragma once

#include <Eigen/Core>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "base/geometry.h"
#include "db/store.h"
#include "learner/model.h"

namespace placekb::learner {

// ---- keys ------------------------------------------------------------------------

// A key with some parts left open.
struct KeyFilter {
  std::optional<std::string> kitchen, human, context, table;
};

// The stored key (one with at least one model) that matches every given part. An
// omitted part defaults to the only value the matching keys have; when they have several,
// Error(Conflict) "ambiguous human: choose one of A, B (--human / human(H))" lists them
// (the first ambiguous part in the order kitchen, human, context, table). Error(NotFound)
// when no stored key matches.
Key resolve_key(const db::Store& store, const KeyFilter& filter);
Key resolve_key(const std::vector<Key>& stored, const KeyFilter& filter);

// ---- the query -------------------------------------------------------------------

enum class Weights { Learned, Uniform };
Weights parse_weights(std::string_view s);  // "learned" / "uniform", else InvalidArgument
const char* weights_name(Weights w);

struct PlacedObject {
  std::string type;  // a VR type or an alias
  double x = 0, y = 0;
};

struct CostmapQuery {
  std::string type;  // a VR type or an alias
  Key key;
  Role role = Role::Destination;
  std::vector<PlacedObject> placed;
  Weights weights = Weights::Learned;
};

// How the answer came about.
enum class CostmapRule { Cut, Relation, Empty };
const char* rule_name(CostmapRule r);  // "cut", "relation", "empty"

// Which VR type a queried name stands for under a key and role (the rule above).
struct TypeResolution {
  std::string requested;                // the name asked for: a VR type or an alias
  std::string type;                     // the VR type used
  std::vector<std::string> candidates;  // the VR types of the name with a model here, by name
};

struct Costmap {
  std::string type;           // the resolved VR type
  TypeResolution resolution;  // how the queried name became `type`
  Key key;
  Role role = Role::Destination;
  std::optional<std::string> surface;  // the model's symbolic location
  std::optional<Box> surface_box;      // its extent, where known
  // The returned components, in index order; `index` is the model's index and
  // `weight` is renormalised (or uniform) over this list.
  std::vector<Component> components;
  CostmapRule rule = CostmapRule::Empty;
  std::string anchor;  // the anchor type of rule Relation, else ""
  // The placed objects with their names resolved to VR types (ignored ones left out),
  // and the component each covers (-1 when it covers nothing). Sorted by (type, x, y).
  struct Placed {
    std::string type;
    double x, y;
    int covers;
  };
  std::vector<Placed> placed;
  std::vector<std::string> ignored;  // placed names without a model, sorted, unique
};

// The mixture density of the (renormalised) components at p: sum of w N(p) with N of
// learner/gaussian.h.
double mixture_density(const std::vector<Component>& components, const Eigen::Vector2d& p);

// Answers queries against one store. It caches models, relations, surfaces and type
// resolutions, and revalidates the cache on each call (db::Store::change_stamp), so a
// learn or import on any connection is seen at the next query and an unchanged store
// costs no SQL beyond that check.
// Not thread-safe (like db::Store): one engine per store per thread.
class CostmapEngine {
 public:
  explicit CostmapEngine(const db::Store& store);
  ~CostmapEngine();
  CostmapEngine(const CostmapEngine&) = delete;
  CostmapEngine& operator=(const CostmapEngine&) = delete;

  // Error(NotFound) when the type is unknown or has no model under the key and role.
  Costmap query(const CostmapQuery& q);

  // The model's symbolic location (SPEC §4): the resolved type's model under the key and
  // role. Error(NotFound) as for query, and when the model has no symbolic location.
  std::string symbolic_location(const std::string& type, const Key& key, Role role);

  // The VR type that query() and symbolic_location() use for a queried name; Error(NotFound)
  // as for query.
  TypeResolution resolve_type(const std::string& name, const Key& key, Role role);

  Key resolve_key(const KeyFilter& filter);
  const db::Store& store() const { return store_; }

 private:
  struct Cache;
  void revalidate();
  const Model* model(const Key& key, const std::string& type, Role role);
  const std::vector<Relation>& relations(const Key& key, const std::string& a,
                                         const std::string& b);
  const std::vector<std::string>& resolve(const std::string& name);
  TypeResolution resolve_queried(const std::string& name, const Key& key, Role role);

  const db::Store& store_;
  db::ChangeStamp seen_;
  std::unique_ptr<Cache> cache_;
};

// One-shot convenience: a fresh engine per call (no caching across calls).
Costmap query_costmap(const db::Store& store, const CostmapQuery& q);

}  // namespace placekb::learner
