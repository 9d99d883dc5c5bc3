// Placement queries from Prolog (SPEC §6): placement_costmap/3, costmap_sample/2,3,
// costmap_samples/3,4, costmap_value/4, symbolic_location/3, and costmap_seed/1.
//
// Longer than the other foreign files: every placement predicate converts the same
// costmap term both ways (answer to term, term back to components, keep-out and grid),
// and those converters are kept beside the predicates that use them.
//
// Each thread keeps one learner::PlacementEngine on its connection to the current store,
// so that repeated queries read models, arrangements, relations and aliases from memory
// (the engines revalidate their caches against the store on every call). Which model
// answers is the query's decision (learner/placement_query.h); this file converts.
//
// Terms:
//   Costmap    = costmap(Components, Grid)                       model(thesis), SPEC §5
//              | costmap(Components, Grid, keepout(Footprint, Placed))   model(arrangement), §8
//   Placed     = [placed(Type, X, Y, Yaw, Footprint), ...]  (a box placed without a yaw is
//                its circumscribed circle, yaw 0)
//   Components = [component(I, W, mean(X,Y), cov(XX,XY,YY), yaw(Mu,Kappa)), ...]
//   Grid       = grid(OriginX, OriginY, Resolution, Cols, Rows, RowLists), row 0 = lowest y,
//                or `none` with grid(false) and for an empty costmap.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>

#include "learner/arrangement.h"
#include "learner/costmap.h"
#include "learner/grid.h"
#include "learner/keepout.h"
#include "learner/placement_query.h"
#include "learner/sampling.h"
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"

namespace placekb::pl {

namespace {

using learner::Component;

// ---- per-thread state ------------------------------------------------------------

struct ThreadEngine {
  std::shared_ptr<const db::Store> store;  // keeps the connection the engine reads alive
  std::unique_ptr<learner::PlacementEngine> engine;
};
thread_local ThreadEngine tl_engine;
thread_local learner::Sampler tl_sampler(0);

learner::PlacementEngine& engine() {
  auto store = current_store_ptr();
  if (!tl_engine.engine || tl_engine.store.get() != store.get()) {
    tl_engine.engine.reset();
    tl_engine.store = std::move(store);
    tl_engine.engine = std::make_unique<learner::PlacementEngine>(*tl_engine.store);
  }
  return *tl_engine.engine;
}

// ---- reading terms ---------------------------------------------------------------

struct Options {
  learner::KeyFilter key;
  learner::Role role = learner::Role::Destination;
  std::vector<learner::PlacedInput> placed;
  learner::ModelChoice model = learner::ModelChoice::Default;
  term_t ignored = 0;  // ignored(L), when given
  double resolution = learner::kDefaultResolution;
  learner::Weights weights = learner::Weights::Learned;
  bool grid = true;
  term_t resolved = 0;  // resolved(T): unified with the VR type used, after the query
};

// A coordinate: a number that is not NaN or infinite (type_error(number, X) otherwise).
double get_coordinate(term_t t) {
  require_bound(t);
  const double v = get_number(t);
  if (!std::isfinite(v)) throw_type_error("number", t);
  return v;
}

// placed(Type, X, Y) or placed(Type, X, Y, Yaw)
learner::PlacedInput get_placed(term_t p) {
  static const functor_t f_placed = functor("placed", 3), f_placed4 = functor("placed", 4);
  const bool four = PL_is_functor(p, f_placed4);
  if (!PL_is_functor(p, f_placed) && !four) throw_type_error("placed", p);
  term_t t = get_arg(1, p), x = get_arg(2, p), y = get_arg(3, p);
  require_bound(t);
  require_bound(x);
  require_bound(y);
  const double xv = get_coordinate(x), yv = get_coordinate(y);
  const auto yaw = four ? std::optional<double>(get_coordinate(get_arg(4, p))) : std::nullopt;
  return {get_type(t), xv, yv, yaw};
}

// The options of placement_costmap/3; symbolic_location/3 reads the first six only.
Options get_options(term_t list, bool query_options) {
  enum {
    kKitchen,
    kHuman,
    kContext,
    kTable,
    kRole,
    kResolved,
    kPlaced,
    kResolution,
    kWeights,
    kGrid,
    kModel,
    kIgnored
  };
  static const OptionNames costmap_names{"kitchen", "human",    "context", "table",
                                         "role",    "resolved", "placed",  "resolution",
                                         "weights", "grid",     "model",   "ignored"};
  static const OptionNames location_names{"kitchen", "human", "context",
                                          "table",   "role",  "resolved"};
  const OptionValues v = read_options(list, query_options ? costmap_names : location_names);
  Options o;
  if (v.has(kResolved)) o.resolved = v[kResolved];
  if (v.has(kKitchen)) o.key.kitchen = get_text(v[kKitchen]);
  if (v.has(kHuman)) o.key.human = get_text(v[kHuman]);
  if (v.has(kContext)) o.key.context = get_text(v[kContext]);
  if (v.has(kTable)) o.key.table = get_text(v[kTable]);
  if (v.has(kRole)) {
    const std::string r = get_text(v[kRole]);
    if (r != "storage" && r != "destination") throw_domain_error("placekb_role", v[kRole]);
    o.role = learner::parse_role(r);
  }
  if (!query_options) return o;
  if (v.has(kPlaced)) {
    for_each_element(v[kPlaced], [&](term_t p) { o.placed.push_back(get_placed(p)); });
  }
  if (v.has(kModel)) {
    const std::string m = get_text(v[kModel]);
    if (m != "thesis" && m != "arrangement") throw_domain_error("placekb_model", v[kModel]);
    o.model = learner::parse_model_choice(m);
  }
  if (v.has(kIgnored)) o.ignored = v[kIgnored];
  if (v.has(kResolution)) {
    const double r = get_number(v[kResolution]);
    if (!(r > 0) || !std::isfinite(r)) throw_domain_error("positive_number", v[kResolution]);
    o.resolution = r;
  }
  if (v.has(kWeights)) {
    const std::string w = get_text(v[kWeights]);
    if (w != "learned" && w != "uniform") throw_domain_error("placekb_weights", v[kWeights]);
    o.weights = learner::parse_weights(w);
  }
  if (v.has(kGrid)) o.grid = get_bool(v[kGrid]);
  return o;
}

// The components of a Costmap term; *grid_out (when given) is its Grid argument.
std::vector<Component> get_components(term_t costmap, term_t* grid_out = nullptr) {
  static const functor_t f_costmap = functor("costmap", 2), f_costmap3 = functor("costmap", 3),
                         f_comp = functor("component", 5), f_mean = functor("mean", 2),
                         f_cov = functor("cov", 3), f_yaw = functor("yaw", 2);
  require_bound(costmap);
  if (!PL_is_functor(costmap, f_costmap) && !PL_is_functor(costmap, f_costmap3))
    throw_type_error("placekb_costmap", costmap);
  if (grid_out) *grid_out = get_arg(2, costmap);
  std::vector<Component> out;
  // One set of term refs for every component: a planner calls costmap_value/4 and
  // costmap_sample/2 in its inner loop, and fresh refs per argument were most of the
  // cost of reading a 15-component arrangement costmap.
  const term_t r = PL_new_term_refs(5);
  if (!r) throw Raised{};
  const term_t mean = r, cov = r + 1, yaw = r + 2, a = r + 3, b = r + 4;
  auto num = [&](size_t i, term_t t) {
    double v = 0;
    if (!PL_get_arg(i, t, a)) throw Raised{};
    return PL_get_float(a, &v) ? v : get_number(a);  // get_number raises the type error
  };
  for_each_element(get_arg(1, costmap), [&](term_t c) {
    if (!PL_is_functor(c, f_comp)) throw_type_error("placekb_component", c);
    Component k;
    if (!PL_get_arg(1, c, b)) throw Raised{};
    k.index = static_cast<int>(get_int_in(b, 0, std::numeric_limits<int>::max()));
    k.weight = num(2, c);
    if (!PL_get_arg(3, c, mean) || !PL_get_arg(4, c, cov) || !PL_get_arg(5, c, yaw)) throw Raised{};
    if (!PL_is_functor(mean, f_mean)) throw_type_error("placekb_mean", mean);
    if (!PL_is_functor(cov, f_cov)) throw_type_error("placekb_cov", cov);
    if (!PL_is_functor(yaw, f_yaw)) throw_type_error("placekb_yaw", yaw);
    k.mean = {num(1, mean), num(2, mean)};
    const double xx = num(1, cov), xy = num(2, cov), yy = num(3, cov);
    k.cov << xx, xy, xy, yy;
    k.yaw_mu = num(1, yaw);
    k.yaw_kappa = num(2, yaw);
    out.push_back(k);
  });
  return out;
}

learner::Footprint get_footprint(term_t t) {
  static const functor_t f_circle = functor("circle", 1), f_box = functor("box", 2);
  learner::Footprint f;
  if (PL_is_functor(t, f_circle)) {
    f.shape = learner::Footprint::Shape::Circle;
    f.length = f.width = get_number(get_arg(1, t));
  } else if (PL_is_functor(t, f_box)) {
    f.shape = learner::Footprint::Shape::Box;
    f.length = get_number(get_arg(1, t));
    f.width = get_number(get_arg(2, t));
  } else {
    throw_type_error("placekb_footprint", t);
  }
  return f;
}

// The keep-out of an arrangement costmap term (costmap/3): the queried type's footprint
// and the placed objects; false for a thesis costmap (costmap/2).
bool get_keepout(term_t costmap, learner::Footprint& self, std::vector<learner::Keepout>& out) {
  static const functor_t f_costmap3 = functor("costmap", 3), f_keepout = functor("keepout", 2),
                         f_placed5 = functor("placed", 5);
  if (!PL_is_functor(costmap, f_costmap3)) return false;
  term_t k = get_arg(3, costmap);
  if (!PL_is_functor(k, f_keepout)) throw_type_error("placekb_keepout", k);
  self = get_footprint(get_arg(1, k));
  for_each_element(get_arg(2, k), [&](term_t p) {
    if (!PL_is_functor(p, f_placed5)) throw_type_error("placed", p);
    learner::Keepout e;
    e.type = get_type(get_arg(1, p));
    e.x = get_number(get_arg(2, p));
    e.y = get_number(get_arg(3, p));
    e.yaw = get_number(get_arg(4, p));
    e.footprint = get_footprint(get_arg(5, p));
    out.push_back(std::move(e));
  });
  return true;
}

// ---- building terms --------------------------------------------------------------

// Builds the list back to front with PL_cons_list (cheaper than PL_unify_list per cell).
bool put_components(term_t list, const std::vector<Component>& cs) {
  static const functor_t f_comp = functor("component", 5), f_mean = functor("mean", 2),
                         f_cov = functor("cov", 3), f_yaw = functor("yaw", 2);
  term_t c = PL_new_term_ref();
  PL_put_nil(list);
  for (auto it = cs.rbegin(); it != cs.rend(); ++it) {
    PL_put_variable(c);
    if (!PL_unify_term(c, PL_FUNCTOR, f_comp, PL_INT64, static_cast<int64_t>(it->index), PL_FLOAT,
                       it->weight, PL_FUNCTOR, f_mean, PL_FLOAT, it->mean.x(), PL_FLOAT,
                       it->mean.y(), PL_FUNCTOR, f_cov, PL_FLOAT, it->cov(0, 0), PL_FLOAT,
                       it->cov(0, 1), PL_FLOAT, it->cov(1, 1), PL_FUNCTOR, f_yaw, PL_FLOAT,
                       it->yaw_mu, PL_FLOAT, it->yaw_kappa) ||
        !PL_cons_list(list, c, list))
      return false;
  }
  return true;
}

bool put_grid(term_t t, const learner::Grid& g) {
  static const functor_t f_grid = functor("grid", 6);
  term_t rows = PL_new_term_ref(), row = PL_new_term_ref(), cell = PL_new_term_ref();
  PL_put_nil(rows);
  for (int r = g.rows - 1; r >= 0; --r) {
    PL_put_nil(row);
    const double* v = g.values.data() + static_cast<size_t>(r) * g.cols;
    for (int c = g.cols - 1; c >= 0; --c) {
      if (!PL_put_float(cell, v[c]) || !PL_cons_list(row, cell, row)) return false;
    }
    if (!PL_cons_list(rows, row, rows)) return false;
  }
  PL_put_variable(t);
  return PL_unify_term(t, PL_FUNCTOR, f_grid, PL_FLOAT, g.origin_x, PL_FLOAT, g.origin_y, PL_FLOAT,
                       g.resolution, PL_INT64, static_cast<int64_t>(g.cols), PL_INT64,
                       static_cast<int64_t>(g.rows), PL_TERM, rows);
}

bool put_footprint(term_t t, const learner::Footprint& f) {
  static const functor_t f_circle = functor("circle", 1), f_box = functor("box", 2);
  PL_put_variable(t);
  if (f.shape == learner::Footprint::Shape::Circle)
    return PL_unify_term(t, PL_FUNCTOR, f_circle, PL_FLOAT, f.length);
  return PL_unify_term(t, PL_FUNCTOR, f_box, PL_FLOAT, f.length, PL_FLOAT, f.width);
}

// keepout(Footprint, [placed(Type, X, Y, Yaw, Footprint), ...])
bool put_keepout(term_t t, const learner::PlacementAnswer& cm) {
  static const functor_t f_keepout = functor("keepout", 2), f_placed5 = functor("placed", 5);
  term_t self = PL_new_term_ref(), list = PL_new_term_ref(), e = PL_new_term_ref(),
         fp = PL_new_term_ref();
  if (!put_footprint(self, cm.footprint)) return false;
  PL_put_nil(list);
  for (auto it = cm.keepout.rbegin(); it != cm.keepout.rend(); ++it) {
    const learner::Footprint f = it->yaw ? it->footprint : learner::without_yaw(it->footprint);
    if (!put_footprint(fp, f)) return false;
    PL_put_variable(e);
    if (!PL_unify_term(e, PL_FUNCTOR, f_placed5, PL_UTF8_CHARS, it->type.c_str(), PL_FLOAT, it->x,
                       PL_FLOAT, it->y, PL_FLOAT, it->yaw.value_or(0.0), PL_TERM, fp) ||
        !PL_cons_list(list, e, list))
      return false;
  }
  PL_put_variable(t);
  return PL_unify_term(t, PL_FUNCTOR, f_keepout, PL_TERM, self, PL_TERM, list);
}

// [placed(Type, X, Y) | placed(Type, X, Y, Yaw), ...]
bool put_placed_list(term_t list, const std::vector<learner::PlacedInput>& v) {
  static const functor_t f3 = functor("placed", 3), f4 = functor("placed", 4);
  term_t e = PL_new_term_ref();
  PL_put_nil(list);
  for (auto it = v.rbegin(); it != v.rend(); ++it) {
    PL_put_variable(e);
    const bool ok = it->yaw ? PL_unify_term(e, PL_FUNCTOR, f4, PL_UTF8_CHARS, it->type.c_str(),
                                            PL_FLOAT, it->x, PL_FLOAT, it->y, PL_FLOAT, *it->yaw)
                            : PL_unify_term(e, PL_FUNCTOR, f3, PL_UTF8_CHARS, it->type.c_str(),
                                            PL_FLOAT, it->x, PL_FLOAT, it->y);
    if (!ok || !PL_cons_list(list, e, list)) return false;
  }
  return true;
}

bool unify_pose(term_t t, const learner::Pose& p) {
  static const functor_t f_pose = functor("pose", 3);
  return check(PL_unify_term(t, PL_FUNCTOR, f_pose, PL_FLOAT, p.x, PL_FLOAT, p.y, PL_FLOAT, p.yaw));
}

// Runs an engine call; NotFound (unknown type, no model) becomes
// existence_error(placekb_type, Type) with the engine's message in the context.
template <class F>
auto with_type_errors(term_t type_term, F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    if (e.kind() != Error::Kind::NotFound || std::strstr(e.what(), "learned models")) throw;
    throw_existence_error("placekb_type", type_term, e.what());
  }
}

// ---- the predicates --------------------------------------------------------------

// The costmap term of an answer: costmap(Components, Grid) from the thesis model,
// costmap(Components, Grid, keepout(Footprint, Placed)) from the arrangement model.
bool put_costmap(term_t out, const learner::PlacementAnswer& a, const Options& o) {
  term_t comps = PL_new_term_ref(), grid = PL_new_term_ref();
  if (!put_components(comps, a.components)) return false;
  if (o.grid && !a.components.empty()) {
    if (!put_grid(grid, learner::make_grid(a, o.resolution))) return false;
  } else {
    static const atom_t a_none = atom("none");
    PL_put_atom(grid, a_none);
  }
  if (!a.has_keepout) {
    static const functor_t f_costmap = functor("costmap", 2);
    return PL_cons_functor(out, f_costmap, comps, grid);
  }
  term_t ko = PL_new_term_ref();
  if (!put_keepout(ko, a)) return false;
  static const functor_t f_costmap3 = functor("costmap", 3);
  return PL_cons_functor(out, f_costmap3, comps, grid, ko);
}

// placement_costmap(+Type, +Options, -Costmap)
foreign_t pl_placement_costmap(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    const std::string type = get_type(a0);
    Options o = get_options(a0 + 1, true);
    auto& e = engine();
    learner::PlacementRequest r{
        type, e.resolve_key(o.key), o.role, std::move(o.placed), o.model, o.weights};
    const learner::PlacementAnswer a = with_type_errors(a0, [&] { return e.query(r); });
    if (o.resolved && !unify_atom(o.resolved, a.type)) return false;
    if (o.ignored) {
      term_t ig = PL_new_term_ref();
      if (!check(put_placed_list(ig, a.ignored)) || !check(PL_unify(o.ignored, ig))) return false;
    }
    term_t out = PL_new_term_ref();
    if (!check(put_costmap(out, a, o))) return false;
    return check(PL_unify(a0 + 2, out));
  });
}

// symbolic_location(+Type, +Options, -Location)
foreign_t pl_symbolic_location(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    const std::string type = get_type(a0);
    const Options o = get_options(a0 + 1, false);
    auto& e = engine().thesis();
    std::string resolved;
    const std::string loc = with_type_errors(a0, [&] {
      const learner::Key key = e.resolve_key(o.key);
      resolved = e.resolve_type(type, key, o.role).type;
      return e.symbolic_location(resolved, key, o.role);
    });
    if (o.resolved && !unify_atom(o.resolved, resolved)) return false;
    return unify_atom(a0 + 2, loc);
  });
}

// The options of costmap_sample/3 and costmap_samples/4: spread(F), 0 < F <= 1.
double get_spread(term_t list) {
  static const OptionNames names{"spread"};
  const OptionValues v = read_options(list, names);
  if (!v.has(0)) return 1.0;
  const double f = get_number(v[0]);  // type_error(number, F) for a non-number
  if (!(f > 0 && f <= 1)) throw_domain_error("placekb_spread", v[0], "0 < F =< 1");
  return f;
}

// One pose from the thread's sampler; nullopt for an empty costmap or when the keep-out
// of an arrangement costmap leaves no room after learner::kMaxTries draws.
std::optional<learner::Pose> sample_one(const std::vector<Component>& cs, bool keepout,
                                        const learner::Footprint& self,
                                        const std::vector<learner::Keepout>& ko, double spread) {
  if (cs.empty()) return std::nullopt;
  if (keepout) return learner::sample_avoiding(cs, self, ko, tl_sampler, spread);
  return tl_sampler.sample(cs, spread);
}

// costmap_sample(+Costmap, -Pose) and costmap_sample(+Costmap, +Options, -Pose): one pose
// from the thread's sampler; fails for an empty costmap or a keep-out without room.
foreign_t sample(term_t costmap, term_t options, term_t pose) {
  const auto cs = get_components(costmap);
  const double spread = options ? get_spread(options) : 1.0;
  learner::Footprint self;
  std::vector<learner::Keepout> ko;
  const bool keepout = !cs.empty() && get_keepout(costmap, self, ko);
  const auto p = sample_one(cs, keepout, self, ko, spread);
  return p && unify_pose(pose, *p);
}

foreign_t pl_costmap_sample(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool { return sample(a0, 0, a0 + 1); });
}

foreign_t pl_costmap_sample3(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool { return sample(a0, a0 + 1, a0 + 2); });
}

// costmap_samples(+Costmap, +N, -Poses) and costmap_samples(+Costmap, +N, +Options,
// -Poses): N poses ([] for an empty costmap); under a keep-out a pose that finds no room
// ends the list early.
foreign_t samples(term_t costmap, term_t count, term_t options, term_t poses) {
  const auto cs = get_components(costmap);
  const int64_t n = get_int64(count);
  if (n < 0) throw_domain_error("not_less_than_zero", count);
  const double spread = options ? get_spread(options) : 1.0;
  learner::Footprint self;
  std::vector<learner::Keepout> ko;
  const bool keepout = !cs.empty() && get_keepout(costmap, self, ko);
  term_t list = PL_copy_term_ref(poses), head = PL_new_term_ref();
  for (int64_t i = 0; i < n; ++i) {
    const auto p = sample_one(cs, keepout, self, ko, spread);
    if (!p) break;
    if (!check(PL_unify_list(list, head, list)) || !unify_pose(head, *p)) return false;
  }
  return check(PL_unify_nil(list));
}

foreign_t pl_costmap_samples(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool { return samples(a0, a0 + 1, 0, a0 + 2); });
}

foreign_t pl_costmap_samples4(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool { return samples(a0, a0 + 1, a0 + 2, a0 + 3); });
}

// costmap_seed(+Seed): reseeds this thread's sampler (deterministic samples afterwards).
foreign_t pl_costmap_seed(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    tl_sampler.seed(get_seed(a0));
    return true;
  });
}

// The scale of a grid term: its maximum cell's raw density, recomputed from the
// components on the grid's geometry. Cached per thread for the last costmap seen, so a
// planner validating many poses against one costmap pays for it once.
struct PeakCache {
  std::vector<double> key;
  double peak = 0;
};
thread_local PeakCache tl_peak;

// REQUIRES: grid is a grid/6 term.
double grid_peak(const std::vector<Component>& cs, term_t grid) {
  const double ox = get_number(get_arg(1, grid)), oy = get_number(get_arg(2, grid)),
               res = get_number(get_arg(3, grid));
  constexpr int64_t kMaxInt = std::numeric_limits<int>::max();
  const int64_t cols = get_int_in(get_arg(4, grid), 0, kMaxInt),
                rows = get_int_in(get_arg(5, grid), 0, kMaxInt);
  std::vector<double> key{ox, oy, res, static_cast<double>(cols), static_cast<double>(rows)};
  for (const auto& c : cs) {
    key.insert(key.end(), {static_cast<double>(c.index), c.weight, c.mean.x(), c.mean.y(),
                           c.cov(0, 0), c.cov(0, 1), c.cov(1, 1)});
  }
  if (key != tl_peak.key) {
    tl_peak.peak =
        learner::make_grid_at(cs, ox, oy, res, static_cast<int>(cols), static_cast<int>(rows)).peak;
    tl_peak.key = std::move(key);
  }
  return tl_peak.peak;
}

// costmap_value(+Costmap, +X, +Y, -Value)
foreign_t pl_costmap_value(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    term_t grid = 0;
    const auto cs = get_components(a0, &grid);
    const double x = get_number(a0 + 1), y = get_number(a0 + 2);
    learner::Costmap cm;
    cm.components = cs;
    double v = 0;
    learner::Footprint self;
    std::vector<learner::Keepout> ko;
    if (get_keepout(a0, self, ko) && learner::in_keepout(cs, self, ko, x, y))
      return unify_float(a0 + 3, 0.0);
    static const functor_t f_grid = functor("grid", 6);
    if (PL_is_functor(grid, f_grid)) {
      const double peak = grid_peak(cs, grid);
      v = peak > 0 ? std::min(1.0, learner::mixture_density(cs, {x, y}) / peak) : 0.0;
    } else {
      v = learner::costmap_value(cm, x, y);
    }
    return unify_float(a0 + 3, v);
  });
}

// costmap_components(+Costmap, -Components): of either term form.
foreign_t pl_costmap_components(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    const auto cs = get_components(a0);
    term_t list = PL_new_term_ref();
    if (!check(put_components(list, cs))) return false;
    return check(PL_unify(a0 + 1, list));
  });
}

}  // namespace

void install_costmap() {
  register_predicates({
      {"placement_costmap", 3, pl_placement_costmap, kDet},
      {"symbolic_location", 3, pl_symbolic_location, kDet},
      {"costmap_sample", 2, pl_costmap_sample, kDet},
      {"costmap_sample", 3, pl_costmap_sample3, kDet},
      {"costmap_samples", 3, pl_costmap_samples, kDet},
      {"costmap_samples", 4, pl_costmap_samples4, kDet},
      {"costmap_value", 4, pl_costmap_value, kDet},
      {"costmap_seed", 1, pl_costmap_seed, kDet},
      {"costmap_components", 2, pl_costmap_components, kDet},
  });
}

}  // namespace placekb::pl
