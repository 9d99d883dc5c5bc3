// Placement queries from Prolog (SPEC §6): placement_costmap/3, costmap_sample/2,
// costmap_samples/3, costmap_value/4, symbolic_location/3, and costmap_seed/1.
//
// Each thread keeps one learner::CostmapEngine on its connection to the current store,
// so that repeated queries read models, relations and aliases from memory (the engine
// revalidates its cache against the store on every call; see learner/costmap.h).
//
// Terms:
//   Costmap    = costmap(Components, Grid)
//   Components = [component(I, W, mean(X,Y), cov(XX,XY,YY), yaw(Mu,Kappa)), ...]
//   Grid       = grid(OriginX, OriginY, Resolution, Cols, Rows, RowLists), row 0 = lowest y,
//                or `none` with grid(false) and for an empty costmap.
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "learner/costmap.h"
#include "learner/grid.h"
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
  std::unique_ptr<learner::CostmapEngine> engine;
};
thread_local ThreadEngine tl_engine;
thread_local learner::Sampler tl_sampler(0);

learner::CostmapEngine& engine() {
  auto store = current_store_ptr();
  if (!tl_engine.engine || tl_engine.store.get() != store.get()) {
    tl_engine.engine.reset();
    tl_engine.store = std::move(store);
    tl_engine.engine = std::make_unique<learner::CostmapEngine>(*tl_engine.store);
  }
  return *tl_engine.engine;
}

// ---- reading terms ---------------------------------------------------------------

struct Options {
  learner::KeyFilter key;
  learner::Role role = learner::Role::Destination;
  std::vector<learner::PlacedObject> placed;
  double resolution = learner::kDefaultResolution;
  learner::Weights weights = learner::Weights::Learned;
  bool grid = true;
  term_t resolved = 0;  // resolved(T): unified with the VR type used, after the query
};

// placed(Type, X, Y)
learner::PlacedObject get_placed(term_t p) {
  static const functor_t f_placed = functor("placed", 3);
  if (!PL_is_functor(p, f_placed)) throw_type_error("placed", p);
  term_t t = get_arg(1, p), x = get_arg(2, p), y = get_arg(3, p);
  require_bound(t);
  require_bound(x);
  require_bound(y);
  const double xv = get_number(x), yv = get_number(y);
  return {get_type(t), xv, yv};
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
    kGrid
  };
  static const OptionNames costmap_names{"kitchen",  "human",  "context",    "table",   "role",
                                         "resolved", "placed", "resolution", "weights", "grid"};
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
  static const functor_t f_costmap = functor("costmap", 2), f_comp = functor("component", 5),
                         f_mean = functor("mean", 2), f_cov = functor("cov", 3),
                         f_yaw = functor("yaw", 2);
  require_bound(costmap);
  if (!PL_is_functor(costmap, f_costmap)) throw_type_error("placekb_costmap", costmap);
  if (grid_out) *grid_out = get_arg(2, costmap);
  std::vector<Component> out;
  for_each_element(get_arg(1, costmap), [&](term_t c) {
    if (!PL_is_functor(c, f_comp)) throw_type_error("placekb_component", c);
    Component k;
    k.index = static_cast<int>(get_int_in(get_arg(1, c), 0, std::numeric_limits<int>::max()));
    k.weight = get_number(get_arg(2, c));
    term_t mean = get_arg(3, c), cov = get_arg(4, c), yaw = get_arg(5, c);
    if (!PL_is_functor(mean, f_mean)) throw_type_error("placekb_mean", mean);
    if (!PL_is_functor(cov, f_cov)) throw_type_error("placekb_cov", cov);
    if (!PL_is_functor(yaw, f_yaw)) throw_type_error("placekb_yaw", yaw);
    k.mean = {get_number(get_arg(1, mean)), get_number(get_arg(2, mean))};
    const double xy = get_number(get_arg(2, cov));
    k.cov << get_number(get_arg(1, cov)), xy, xy, get_number(get_arg(3, cov));
    k.yaw_mu = get_number(get_arg(1, yaw));
    k.yaw_kappa = get_number(get_arg(2, yaw));
    out.push_back(k);
  });
  return out;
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

// placement_costmap(+Type, +Options, -Costmap)
foreign_t pl_placement_costmap(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    const std::string type = get_type(a0);
    const Options o = get_options(a0 + 1, true);
    auto& e = engine();
    learner::Costmap cm = with_type_errors(a0, [&] {
      return e.query({type, e.resolve_key(o.key), o.role, o.placed, o.weights});
    });
    if (o.resolved && !unify_atom(o.resolved, cm.type)) return false;
    term_t comps = PL_new_term_ref(), grid = PL_new_term_ref(), out = PL_new_term_ref();
    if (!check(put_components(comps, cm.components))) return false;
    if (o.grid && !cm.components.empty()) {
      if (!check(put_grid(grid, learner::make_grid(cm, o.resolution)))) return false;
    } else {
      static const atom_t a_none = atom("none");
      PL_put_atom(grid, a_none);
    }
    static const functor_t f_costmap = functor("costmap", 2);
    if (!check(PL_cons_functor(out, f_costmap, comps, grid))) return false;
    return check(PL_unify(a0 + 2, out));
  });
}

// symbolic_location(+Type, +Options, -Location)
foreign_t pl_symbolic_location(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    const std::string type = get_type(a0);
    const Options o = get_options(a0 + 1, false);
    auto& e = engine();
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

// costmap_sample(+Costmap, -pose(X, Y, Yaw)): one pose from the thread's sampler; fails
// for an empty costmap.
foreign_t pl_costmap_sample(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    const auto cs = get_components(a0);
    if (cs.empty()) return false;
    return unify_pose(a0 + 1, tl_sampler.sample(cs));
  });
}

// costmap_samples(+Costmap, +N, -Poses): N poses ([] for an empty costmap).
foreign_t pl_costmap_samples(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    const auto cs = get_components(a0);
    const int64_t n = get_int64(a0 + 1);
    if (n < 0) throw_domain_error("not_less_than_zero", a0 + 1);
    term_t list = PL_copy_term_ref(a0 + 2), head = PL_new_term_ref();
    if (!cs.empty()) {
      for (int64_t i = 0; i < n; ++i) {
        if (!check(PL_unify_list(list, head, list)) || !unify_pose(head, tl_sampler.sample(cs)))
          return false;
      }
    }
    return check(PL_unify_nil(list));
  });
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

}  // namespace

void install_costmap() {
  register_predicates({
      {"placement_costmap", 3, pl_placement_costmap, kDet},
      {"symbolic_location", 3, pl_symbolic_location, kDet},
      {"costmap_sample", 2, pl_costmap_sample, kDet},
      {"costmap_samples", 3, pl_costmap_samples, kDet},
      {"costmap_value", 4, pl_costmap_value, kDet},
      {"costmap_seed", 1, pl_costmap_seed, kDet},
  });
}

}  // namespace placekb::pl
