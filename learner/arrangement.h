// The arrangement model (SPEC §8): seats learned from the dishes and cutlery, every type's
// placements modelled in the frame of its seat and pooled over seats, shared objects at
// table level, conditional costmaps given what is placed at a seat, footprints as keep-out.
//
// Frames. A seat is a pose (x, y, facing), facing the direction from the person into the
// table. Its frame has right = (sin f, -cos f) and forward = (cos f, sin f); a map point p
// is z = R(f) (p - o) with the rows of R(f) right and forward, and p = o + R(f)^T z. A
// yaw is stored relative to facing. The table frame (shared objects) is the identity:
// o = 0, f = pi/2 (right = +x, forward = +y).
//
// Where each part lives:
//  - learner/arrangement_frames.cpp: the frames above, placement classes by name, the
//    density with nothing placed;
//  - learner/seats.cpp: how seats are learned (seats.h says how);
//  - learner/relative_mixture.cpp: the pooled relative mixture of one type and how its k
//    and covariance floor are chosen by held-out likelihood (relative_mixture.h);
//  - learner/arrangement_fit.cpp: fitting a key: seats, class shapes, per-type models,
//    the offsets of each type from each anchor type at the same seat;
//  - learner/arrangement.cpp: the conditional costmap (which seats, which anchor);
//  - learner/keepout.cpp: the keep-out: overlap, sampling that avoids it, the grid mask;
//  - learner/arrangement_store.cpp: the tables, fitting every key, the placing order.
//
// Density. A seat-bound type t has one relative mixture (pi_k, mu_k, S_k) pooled over the
// seats and per-seat weights w_s; its density with nothing placed is
//   p_t(x) = sum_s w_s sum_k pi_k N(R_s (x - o_s); mu_k, S_k).
// A type with fewer than 10 placements takes its placement class's shape (only weights
// fitted); others may choose it when it predicts better.
#pragma once

#include <Eigen/Core>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "base/geometry.h"
#include "db/store.h"
#include "learner/footprint.h"
#include "learner/grid.h"
#include "learner/keepout.h"
#include "learner/model.h"
#include "learner/sampling.h"

namespace placekb::learner {

// ---- frames -------------------------------------------------------------------------
struct Seat {
  double x = 0, y = 0, facing = 0;  // facing: from the person into the table (rad)
  double weight = 0;                // share of the dish and cutlery placements (smoothed)
  int n = 0;                        // dish and cutlery placements assigned
};
// Rows: right, forward.
Eigen::Matrix2d seat_rotation(double facing);
Eigen::Vector2d to_seat_frame(const Seat& s, const Eigen::Vector2d& p);
Eigen::Vector2d from_seat_frame(const Seat& s, const Eigen::Vector2d& z);
// Into the box across its nearest edge from p: 0 (from xmin), pi (from xmax), pi/2 (from
// ymin), -pi/2 (from ymax); ties in that order.
double facing_from_box(const Box& box, const Eigen::Vector2d& p);

// ---- placement classes (table placement_classes) ---------------------------------------
using ClassTable = std::map<std::string, std::string>;  // VR type -> class
ClassTable load_classes(const db::Store& store);
// Error(InvalidArgument) for an empty type or class.
void set_class(const db::Store& store, const std::string& type, const std::string& cls);
std::string class_of(const ClassTable& t, const std::string& type);  // "other" if none

// ---- the model ------------------------------------------------------------------------
struct RelComponent {
  double weight = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();  // (right, forward) or map (table scope)
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  double yaw_mu = 0, yaw_kappa = 0;  // relative to facing
};

// A type's own model (anchor "") or its offset from a placed anchor type (seat-frame
// offsets; seat >= 0 for a seat's own shrunk offsets, -1 for the pooled ones).
struct RelModel {
  std::string type, anchor;
  std::string anchor_class;  // the anchor's placement class (offset models)
  int seat = -1;
  bool table = false;  // scope: table-level (shared objects) instead of per seat
  std::string choice;  // how its shape was chosen, e.g. "k=2 floor=0.01", "class dish"
  int n = 0;           // placements (or pairs) fitted
  double spread = 0;   // sum_k pi_k sqrt(det S_k): anchors with less spread first
  std::vector<double> seat_weights;  // w_s (own seat-bound models)
  std::vector<RelComponent> components;
};

struct Arrangement {
  Key key;
  std::vector<Seat> seats;
  std::map<std::string, RelModel> models;                                      // by type
  std::map<std::pair<std::string, std::string>, RelModel> pooled_offsets;      // (type, anchor)
  std::map<std::tuple<std::string, std::string, int>, RelModel> seat_offsets;  // + seat

  const RelModel* model(const std::string& type) const;
  // The offset model of type o from anchor a at seat s (seat's own, else pooled), or null.
  const RelModel* offset(const std::string& o, const std::string& a, int s) const;
};

// A destination placement as the learner sees it.
struct ArrangementPoint {
  std::string type;
  double x = 0, y = 0;
  std::optional<double> yaw;
  std::optional<int64_t> episode;  // none for CSV rows
  double time = 0;                 // when it was put down (episodes)
  bool operator==(const ArrangementPoint&) const = default;
};

struct ArrangementOptions {
  uint64_t seed = 0;
  int max_seats = 12;
  int min_own = 10;  // fewer placements: the type takes its class's shape
};

// Fits seats, per-type models and offsets. `box` is the table's extent (nullopt: the
// placements' extent). Types of class "other" are seat-bound or table-level, whichever
// predicts better. Error(InvalidInput) when there are no dish or cutlery placements.
Arrangement fit_arrangement(const std::vector<ArrangementPoint>& points, const ClassTable& classes,
                            const FootprintTable& footprints, std::optional<Box> box,
                            const ArrangementOptions& opt = {});

// log p_t(x) with nothing placed (the mixture over seats, or the table mixture).
// -inf for a type without a model.
double arrangement_log_density(const Arrangement& a, const std::string& type,
                               const Eigen::Vector2d& p);

// ---- the store (tables seats, arrangement_models, arrangement_components) ---------------
void save_arrangement(const db::Store& store, const Arrangement& a);  // replaces the key's
std::optional<Arrangement> load_arrangement(const db::Store& store, const Key& key);
std::vector<Key> arrangement_keys(const db::Store& store);
// The points of a key from the store's complete destination placements; box from the
// most frequent destination surface's `surfaces` row, when there is one.
std::vector<ArrangementPoint> arrangement_points(const db::Store& store, const Key& key,
                                                 std::optional<Box>* box = nullptr);
// What the arrangements are fitted from: every key with complete placements (its points
// and table box, as arrangement_points reads them), the classes and footprints, and the
// stored keys without complete placements left (`stale`). A writer compares it, under its
// write lock, with what it fitted, to see whether an ingest came in between.
struct ArrangementInputs {
  struct KeyPoints {
    Key key;
    std::vector<ArrangementPoint> points;
    std::optional<Box> box;
    bool operator==(const KeyPoints& o) const {
      const auto boxes = [](const std::optional<Box>& a, const std::optional<Box>& b) {
        return a.has_value() == b.has_value() && (!a || (a->xmin == b->xmin && a->ymin == b->ymin &&
                                                         a->xmax == b->xmax && a->ymax == b->ymax));
      };
      return key == o.key && points == o.points && boxes(box, o.box);
    }
  };
  ClassTable classes;
  FootprintTable footprints;
  std::vector<KeyPoints> keys;
  std::vector<Key> stale;
  bool operator==(const ArrangementInputs&) const = default;
};
// exclude: placement pks left out (learner/outside.h: rows outside their surface).
ArrangementInputs read_arrangement_inputs(const db::Store& store,
                                          const std::set<int64_t>& exclude = {});
// The arrangements fitted from `in` without touching the store: a key without dish or
// cutlery placements gets no seats (saving it deletes its rows), as does every stale key.
struct ArrangementFits {
  std::vector<Arrangement> arrangements;
  std::vector<Key> stale;
  int fitted = 0;  // keys with seats
  ArrangementInputs inputs;
};
ArrangementFits fit_arrangements(ArrangementInputs in, const ArrangementOptions& opt = {});
// Both: reads, then fits.
ArrangementFits fit_arrangements(const db::Store& store, const ArrangementOptions& opt = {});
// Writes them (one transaction, or a savepoint inside the caller's).
void save_arrangements(const db::Store& store, const ArrangementFits& fits);
// Both: fits, then stores; returns the number of keys fitted.
int learn_arrangements(const db::Store& store, const ArrangementOptions& opt = {});

// ---- the conditional query -------------------------------------------------------------
struct PlacedPose {
  std::string type;  // VR type
  double x = 0, y = 0;
  std::optional<double> yaw;
};

struct ArrangementCostmap {
  std::string type;
  std::vector<Component> components;  // map frame, weights sum to 1 (empty: nothing left)
  std::vector<int> seat_of;           // per component: its seat, -1 at table level
  Footprint footprint;                // the queried type's own
  std::vector<Keepout> keepout;       // every placed object
  std::vector<PlacedPose> ignored;    // placed objects that no seat explains
  std::string rule;                   // "started", "empty seats", "table", "full"
  // Per component: the placed type whose offset it follows ("" for the seat's own model).
  std::vector<std::string> anchor_of;
  // The placed objects a seat explains, in their order, with that seat (-1: table level).
  struct Explained {
    PlacedPose placed;
    int seat = -1;
  };
  std::vector<Explained> explained;
};

// The costmap of o given the placed objects: the seats that hold placed objects and lack
// an o come first ("started"); else every seat without placed objects ("empty seats");
// none left: empty ("full"). Error(NotFound) when o has no model.
ArrangementCostmap arrangement_costmap(const Arrangement& a, const std::string& o,
                                       const std::vector<PlacedPose>& placed,
                                       const FootprintTable& footprints);

// Answers arrangement queries against one store, caching the arrangements, footprints and
// type resolutions; revalidated through the store's change stamp on every call (like
// CostmapEngine). Not thread-safe.
class ArrangementEngine {
 public:
  explicit ArrangementEngine(const db::Store& store);
  // The key's arrangement, or null when none is learned.
  const Arrangement* arrangement(const Key& key);
  // The VR type `name` stands for that has a model in `a` (the one fitted on most
  // placements, ties by name), or "" when none has.
  std::string resolve(const Arrangement& a, const std::string& name);
  // Placed names are resolved as the queried one, preferring the queried type `o` when
  // the name stands for it; a name without a model keeps its first VR type (it then
  // anchors nothing and is ignored, but stays in the keep-out with its footprint).
  // Error(NotFound) when the key has no arrangement or o has no model in it.
  ArrangementCostmap query(const Key& key, const std::string& type, std::vector<PlacedPose> placed);
  // The destination surface's extent (grid clipping), where known.
  std::optional<Box> surface_box(const Key& key);
  const FootprintTable& footprints();

 private:
  void revalidate();
  const db::Store& store_;
  db::ChangeStamp seen_{};
  bool valid_ = false;
  std::map<Key, std::optional<Arrangement>> arr_;
  std::map<Key, std::optional<Box>> box_;
  std::map<std::string, std::vector<std::string>> names_;
  std::optional<FootprintTable> fp_;
};

// ---- placing order --------------------------------------------------------------------
// Types in the order the episodes of the key placed them (mean rank of each type's first
// placement per episode, ties by name). Error(NotFound) when the key has no episodes.
std::vector<std::string> placement_order(const db::Store& store, const Key& key);

}  // namespace placekb::learner
