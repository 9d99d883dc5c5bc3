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
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "learner/costmap.h"
#include "learner/grid.h"
#include "learner/sampling.h"
#include "prolog/pl_support.h"

namespace {

using namespace placekb;
using namespace placekb::pl;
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

// ---- errors ----------------------------------------------------------------------

// error(existence_error(Kind, Culprit), context(placekb:Name/Arity, Message)).
[[noreturn]] void existence(const char* kind, term_t culprit, const char* name, int arity,
                            std::string_view message) {
  term_t ex = PL_new_term_ref();
  if (ex &&
      PL_unify_term(ex, PL_FUNCTOR_CHARS, "error", 2, PL_FUNCTOR_CHARS, "existence_error", 2,
                    PL_CHARS, kind, PL_TERM, culprit, PL_FUNCTOR_CHARS, "context", 2,
                    PL_FUNCTOR_CHARS, ":", 2, PL_CHARS, "placekb", PL_FUNCTOR_CHARS, "/", 2,
                    PL_CHARS, name, PL_INT, arity, PL_UTF8_STRING, std::string(message).c_str()))
    PL_raise_exception(ex);
  throw Raised{};
}

// ---- reading terms ---------------------------------------------------------------

functor_t functor(const char* name, int arity) {
  return PL_new_functor(PL_new_atom(name), arity);
}

term_t arg(int i, term_t t) {
  term_t a = PL_new_term_ref();
  if (!a || !PL_get_arg(i, t, a)) throw Raised{};
  return a;
}

// Calls f(head) for each element of a proper list; type_error(list, T) otherwise.
template <class F>
void for_each(term_t list, F&& f) {
  // Rejects cyclic and partial lists before walking: the walk would not terminate.
  if (PL_skip_list(list, 0, nullptr) != PL_LIST) throw_type_error("list", list);
  term_t tail = PL_copy_term_ref(list);
  term_t head = PL_new_term_ref();
  while (PL_get_list(tail, head, tail)) f(head);
  if (!PL_get_nil(tail)) throw_type_error("list", list);
}

std::string atom_text(term_t t, const char* domain) {
  if (PL_is_variable(t)) {
    PL_instantiation_error(t);
    throw Raised{};
  }
  if (!PL_is_atom(t) && !PL_is_string(t)) throw_type_error(domain, t);
  return get_text(t);
}

struct Options {
  learner::KeyFilter key;
  learner::Role role = learner::Role::Destination;
  std::vector<learner::PlacedObject> placed;
  double resolution = learner::kDefaultResolution;
  learner::Weights weights = learner::Weights::Learned;
  bool grid = true;
};

learner::PlacedObject get_placed(term_t p) {
  static const functor_t f = functor("placed", 3);
  if (!PL_is_functor(p, f)) throw_type_error("placed", p);
  term_t t = arg(1, p), x = arg(2, p), y = arg(3, p);
  if (PL_is_variable(t) || PL_is_variable(x) || PL_is_variable(y)) {
    PL_instantiation_error(p);
    throw Raised{};
  }
  double xv = 0, yv = 0;
  if (!PL_get_float(x, &xv)) throw_type_error("number", x);
  if (!PL_get_float(y, &yv)) throw_type_error("number", y);
  std::string type;
  if (PL_is_atom(t) || PL_is_string(t) || PL_is_functor(t, functor(":", 2)))
    type = get_type(t);
  else
    throw_type_error("type_name", t);
  return {std::move(type), xv, yv};
}

Options get_options(term_t list, bool query_options) {
  Options o;
  static const functor_t f_kitchen = functor("kitchen", 1), f_human = functor("human", 1),
                         f_context = functor("context", 1), f_table = functor("table", 1),
                         f_role = functor("role", 1), f_placed = functor("placed", 1),
                         f_resolution = functor("resolution", 1), f_weights = functor("weights", 1),
                         f_grid = functor("grid", 1), f_eq = functor("=", 2);
  if (PL_is_variable(list)) {
    PL_instantiation_error(list);
    throw Raised{};
  }
  for_each(list, [&](term_t opt) {
    term_t v;
    functor_t f;
    if (PL_is_functor(opt, f_eq)) {  // Name = Value, as library(option) accepts
      term_t n = arg(1, opt);
      atom_t name;
      if (!PL_get_atom(n, &name)) throw_type_error("option", opt);
      f = PL_new_functor(name, 1);
      v = arg(2, opt);
    } else if (PL_get_functor(opt, &f) && PL_functor_arity(f) == 1) {
      v = arg(1, opt);
    } else {
      throw_type_error("option", opt);
    }
    if (f == f_kitchen)
      o.key.kitchen = atom_text(v, "atom");
    else if (f == f_human)
      o.key.human = atom_text(v, "atom");
    else if (f == f_context)
      o.key.context = atom_text(v, "atom");
    else if (f == f_table)
      o.key.table = atom_text(v, "atom");
    else if (f == f_role) {
      const std::string r = atom_text(v, "atom");
      if (r != "storage" && r != "destination") throw_domain_error("placekb_role", v);
      o.role = learner::parse_role(r);
    } else if (!query_options) {
      return;  // symbolic_location/3 ignores costmap options
    } else if (f == f_placed) {
      if (PL_is_variable(v)) {
        PL_instantiation_error(v);
        throw Raised{};
      }
      for_each(v, [&](term_t p) { o.placed.push_back(get_placed(p)); });
    } else if (f == f_resolution) {
      double r = 0;
      if (!PL_get_float(v, &r)) throw_type_error("number", v);
      if (!(r > 0) || !std::isfinite(r)) throw_domain_error("positive_number", v);
      o.resolution = r;
    } else if (f == f_weights) {
      const std::string w = atom_text(v, "atom");
      if (w != "learned" && w != "uniform") throw_domain_error("placekb_weights", v);
      o.weights = learner::parse_weights(w);
    } else if (f == f_grid) {
      o.grid = get_bool(v);
    }
    // Unknown options are ignored, as SWI-Prolog's option lists are.
  });
  return o;
}

double get_num(term_t t) {
  double v = 0;
  if (!PL_get_float(t, &v)) throw_type_error("number", t);
  return v;
}

// Components from a Costmap term (or a bare component list).
std::vector<Component> get_components(term_t costmap, term_t* grid_out = nullptr) {
  static const functor_t f_costmap = functor("costmap", 2), f_comp = functor("component", 5),
                         f_mean = functor("mean", 2), f_cov = functor("cov", 3),
                         f_yaw = functor("yaw", 2);
  if (PL_is_variable(costmap)) {
    PL_instantiation_error(costmap);
    throw Raised{};
  }
  if (!PL_is_functor(costmap, f_costmap)) throw_type_error("placekb_costmap", costmap);
  if (grid_out) *grid_out = arg(2, costmap);
  std::vector<Component> out;
  for_each(arg(1, costmap), [&](term_t c) {
    if (!PL_is_functor(c, f_comp)) throw_type_error("placekb_component", c);
    Component k;
    int64_t index = 0;
    if (!PL_get_int64(arg(1, c), &index)) throw_type_error("integer", arg(1, c));
    k.index = static_cast<int>(index);
    k.weight = get_num(arg(2, c));
    term_t mean = arg(3, c), cov = arg(4, c), yaw = arg(5, c);
    if (!PL_is_functor(mean, f_mean)) throw_type_error("placekb_mean", mean);
    if (!PL_is_functor(cov, f_cov)) throw_type_error("placekb_cov", cov);
    if (!PL_is_functor(yaw, f_yaw)) throw_type_error("placekb_yaw", yaw);
    k.mean = {get_num(arg(1, mean)), get_num(arg(2, mean))};
    const double xy = get_num(arg(2, cov));
    k.cov << get_num(arg(1, cov)), xy, xy, get_num(arg(3, cov));
    k.yaw_mu = get_num(arg(1, yaw));
    k.yaw_kappa = get_num(arg(2, yaw));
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
// existence_error(placekb_type, Type) with the engine's message as context.
template <class F>
auto with_type_errors(term_t type_term, const char* name, int arity, F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    if (e.kind() != Error::Kind::NotFound || std::strstr(e.what(), "learned models")) throw;
    existence("placekb_type", type_term, name, arity, e.what());
  }
}

// ---- the predicates --------------------------------------------------------------

// placement_costmap(+Type, +Options, -Costmap)
foreign_t pl_placement_costmap(term_t a0, int, control_t) {
  return guarded([&]() -> bool {
    const std::string type = get_type(a0);
    const Options o = get_options(a0 + 1, true);
    auto& e = engine();
    learner::Costmap cm = with_type_errors(a0, "placement_costmap", 3, [&] {
      return e.query({type, e.resolve_key(o.key), o.role, o.placed, o.weights});
    });
    term_t comps = PL_new_term_ref(), grid = PL_new_term_ref(), out = PL_new_term_ref();
    if (!check(put_components(comps, cm.components))) return false;
    if (o.grid && !cm.components.empty()) {
      if (!check(put_grid(grid, learner::make_grid(cm, o.resolution)))) return false;
    } else if (!check(PL_put_atom_chars(grid, "none"))) {
      return false;
    }
    static const functor_t f_costmap = functor("costmap", 2);
    if (!check(PL_cons_functor(out, f_costmap, comps, grid))) return false;
    return check(PL_unify(a0 + 2, out));
  });
}

// symbolic_location(+Type, +Options, -Location)
foreign_t pl_symbolic_location(term_t a0, int, control_t) {
  return guarded([&]() -> bool {
    const std::string type = get_type(a0);
    const Options o = get_options(a0 + 1, false);
    auto& e = engine();
    const std::string loc = with_type_errors(a0, "symbolic_location", 3, [&] {
      return e.symbolic_location(type, e.resolve_key(o.key), o.role);
    });
    return unify_atom(a0 + 2, loc);
  });
}

// costmap_sample(+Costmap, -pose(X, Y, Yaw)): one pose from the thread's sampler; fails
// for an empty costmap.
foreign_t pl_costmap_sample(term_t a0, int, control_t) {
  return guarded([&]() -> bool {
    const auto cs = get_components(a0);
    if (cs.empty()) return false;
    return unify_pose(a0 + 1, tl_sampler.sample(cs));
  });
}

// costmap_samples(+Costmap, +N, -Poses): N poses ([] for an empty costmap).
foreign_t pl_costmap_samples(term_t a0, int, control_t) {
  return guarded([&]() -> bool {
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
foreign_t pl_costmap_seed(term_t a0, int, control_t) {
  return guarded([&]() -> bool {
    const int64_t s = get_int64(a0);
    tl_sampler.seed(static_cast<uint64_t>(s));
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

double grid_peak(const std::vector<Component>& cs, term_t grid) {
  static const functor_t f_grid = functor("grid", 6);
  if (!PL_is_functor(grid, f_grid)) throw_type_error("placekb_grid", grid);
  const double ox = get_num(arg(1, grid)), oy = get_num(arg(2, grid)), res = get_num(arg(3, grid));
  const int64_t cols = get_int64(arg(4, grid)), rows = get_int64(arg(5, grid));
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
foreign_t pl_costmap_value(term_t a0, int, control_t) {
  return guarded([&]() -> bool {
    term_t grid = 0;
    const auto cs = get_components(a0, &grid);
    const double x = get_num(a0 + 1), y = get_num(a0 + 2);
    learner::Costmap cm;
    cm.components = cs;
    double v = 0;
    if (PL_is_functor(grid, functor("grid", 6))) {
      const double peak = grid_peak(cs, grid);
      v = peak > 0 ? std::min(1.0, learner::mixture_density(cs, {x, y}) / peak) : 0.0;
    } else {
      v = learner::costmap_value(cm, x, y);
    }
    return unify_float(a0 + 3, v);
  });
}

}  // namespace

extern "C" void placekb_install_costmap() {
  auto reg = [](const char* name, int arity, pl_function_t f) {
    PL_register_foreign_in_module("placekb", name, arity, f, PL_FA_VARARGS);
  };
  reg("placement_costmap", 3, reinterpret_cast<pl_function_t>(pl_placement_costmap));
  reg("symbolic_location", 3, reinterpret_cast<pl_function_t>(pl_symbolic_location));
  reg("costmap_sample", 2, reinterpret_cast<pl_function_t>(pl_costmap_sample));
  reg("costmap_samples", 3, reinterpret_cast<pl_function_t>(pl_costmap_samples));
  reg("costmap_value", 4, reinterpret_cast<pl_function_t>(pl_costmap_value));
  reg("costmap_seed", 1, reinterpret_cast<pl_function_t>(pl_costmap_seed));
}
