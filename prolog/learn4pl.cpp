// Learned placement models from Prolog (SPEC §6):
//   placekb_learn(+Options)
//   placement_component(?Key, ?Role, ?Index, ?Weight, ?mean(X,Y), ?cov(XX,XY,YY), ?yaw(Mu,Kappa))
//   placement_relation(?Key, ?TypeA, ?CompA, ?TypeB, ?CompB)
// Key is key(Kitchen, Human, Context, Table, Type). For placement_relation the Type of
// Key is TypeA (so a component and its relations share one Key term); key/4 without the
// type is accepted too. Type arguments go through aliases (spoon -> SpoonSoup, ...).
//
// Models are read through learner/model.h only. A bound key and type go to load_model();
// otherwise, and for relations, the cursors read every model or relation (a store holds a
// few dozen models) and filter on the bound arguments in memory.
#include <array>
#include <limits>
#include <set>

#include "db/aliases.h"
#include "learner/learn.h"
#include "learner/model.h"
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"
#include "reasoner/placements.h"

namespace placekb::pl {

namespace {

bool is_bound(term_t t) {
  return !PL_is_variable(t);
}

// ---- keys -------------------------------------------------------------------------

// The bound parts of a key(K, H, C, T[, Type]) argument; an unbound Key binds nothing.
struct KeyPattern {
  std::optional<std::string> kitchen, human, context, table, type;
  bool bound = false;
  int arity = 5;

  bool matches(const learner::Key& k) const {
    return (!kitchen || *kitchen == k.kitchen) && (!human || *human == k.human) &&
           (!context || *context == k.context) && (!table || *table == k.table);
  }
  // The key when all four parts are bound.
  std::optional<learner::Key> full() const {
    if (!kitchen || !human || !context || !table) return std::nullopt;
    return learner::Key{*kitchen, *human, *context, *table};
  }
};

KeyPattern get_key(term_t t) {
  static const atom_t a_key = atom("key");
  KeyPattern k;
  if (!is_bound(t)) return k;
  atom_t name;
  size_t arity;
  if (!PL_get_name_arity(t, &name, &arity) || name != a_key || (arity != 4 && arity != 5))
    throw_type_error("placement_key", t);
  k.bound = true;
  k.arity = static_cast<int>(arity);
  std::optional<std::string>* parts[] = {&k.kitchen, &k.human, &k.context, &k.table};
  for (size_t i = 0; i < 4; ++i) *parts[i] = get_opt_text(get_arg(i + 1, t));
  if (arity == 5) k.type = get_opt_type(get_arg(5, t));
  return k;
}

// VR types a bound type name stands for; nullopt = any type; empty set = none.
std::optional<std::set<std::string>> type_set(const db::Store& s,
                                              const std::optional<std::string>& name) {
  if (!name) return std::nullopt;
  auto v = db::resolve_type(s, *name);
  return std::set<std::string>(v.begin(), v.end());
}

// Unifies the key argument with a stored key. Bound type arguments were matched through
// aliases already and are not unified again (key(_,_,_,_,spoon) matches SpoonSoup).
bool unify_key(term_t t, const KeyPattern& pat, const learner::Key& key, const std::string& type) {
  static const functor_t f_key = functor("key", 5);
  if (!pat.bound) {
    term_t args = PL_new_term_refs(5);
    if (!unify_atom(args, key.kitchen) || !unify_atom(args + 1, key.human) ||
        !unify_atom(args + 2, key.context) || !unify_atom(args + 3, key.table) ||
        !unify_atom(args + 4, type))
      return false;
    term_t c = PL_new_term_ref();
    check(PL_cons_functor_v(c, f_key, args));
    return check(PL_unify(t, c));
  }
  const std::string* vals[] = {&key.kitchen, &key.human, &key.context, &key.table};
  for (size_t i = 0; i < 4; ++i) {
    if (!unify_atom(get_arg(i + 1, t), *vals[i])) return false;
  }
  if (pat.arity == 5 && !pat.type) return unify_atom(get_arg(5, t), type);
  return true;
}

template <class Row>
struct VectorCursor : RowCursor<Row> {
  KeyPattern key;
  std::array<bool, 7> bound{};
};

// ---- placement_component/7 --------------------------------------------------------

struct ComponentRow {
  learner::Key key;
  std::string type;
  learner::Role role;
  learner::Component c;
};

foreign_t pl_placement_component(term_t a0, int, control_t ctx) {
  return nondet<VectorCursor<ComponentRow>>(
      ctx,
      [&] {
        const db::Store& s = current_store();
        auto c = std::make_unique<VectorCursor<ComponentRow>>();
        c->key = get_key(a0);
        std::optional<learner::Role> role;
        if (auto r = get_opt_text(a0 + 1)) role = learner::parse_role(*r);  // domain_error
        std::optional<int64_t> idx;
        if (is_bound(a0 + 2)) idx = get_int64(a0 + 2);
        auto types = type_set(s, c->key.type);
        auto add = [&](const learner::Model& m) {
          for (const auto& comp : m.components) {
            if (!idx || comp.index == *idx) c->rows.push_back({m.key, m.type, m.role, comp});
          }
        };
        if (auto key = c->key.full(); key && types) {
          // One model per (type, role), in the order of load_models().
          for (const auto& type : *types) {
            for (learner::Role r : {learner::Role::Destination, learner::Role::Storage}) {
              if (role && r != *role) continue;
              if (auto m = learner::load_model(s, *key, type, r)) add(*m);
            }
          }
          return c;
        }
        for (auto& m : learner::load_models(s)) {  // by key, type, role; components by index
          if (c->key.matches(m.key) && (!role || m.role == *role) &&
              (!types || types->count(m.type)))
            add(m);
        }
        return c;
      },
      [&](VectorCursor<ComponentRow>& c) {
        static const functor_t f_mean = functor("mean", 2), f_cov = functor("cov", 3),
                               f_yaw = functor("yaw", 2);
        const ComponentRow& r = c.row();
        const learner::Component& k = r.c;
        return unify_key(a0, c.key, r.key, r.type) &&
               unify_atom(a0 + 1, learner::role_name(r.role)) && unify_int64(a0 + 2, k.index) &&
               unify_float(a0 + 3, k.weight) &&
               unify_floats(a0 + 4, f_mean, {k.mean.x(), k.mean.y()}) &&
               unify_floats(a0 + 5, f_cov, {k.cov(0, 0), k.cov(0, 1), k.cov(1, 1)}) &&
               unify_floats(a0 + 6, f_yaw, {k.yaw_mu, k.yaw_kappa});
      });
}

// ---- placement_relation/5 ---------------------------------------------------------

foreign_t pl_placement_relation(term_t a0, int, control_t ctx) {
  return nondet<VectorCursor<learner::Relation>>(
      ctx,
      [&] {
        const db::Store& s = current_store();
        auto c = std::make_unique<VectorCursor<learner::Relation>>();
        c->key = get_key(a0);
        auto ta = get_opt_type(a0 + 1);
        auto tb = get_opt_type(a0 + 3);
        std::optional<int64_t> ca, cb;
        if (is_bound(a0 + 2)) ca = get_int64(a0 + 2);
        if (is_bound(a0 + 4)) cb = get_int64(a0 + 4);
        auto key_types = type_set(s, c->key.type);
        auto a_types = type_set(s, ta);
        auto b_types = type_set(s, tb);
        c->bound[1] = ta.has_value();
        c->bound[3] = tb.has_value();
        // by key, type_a, comp_a, type_b
        for (auto& r : learner::load_relations(s)) {
          if (!c->key.matches(r.key) || (ca && r.comp_a != *ca) || (cb && r.comp_b != *cb))
            continue;
          if (key_types && !key_types->count(r.type_a)) continue;
          if (a_types && !a_types->count(r.type_a)) continue;
          if (b_types && !b_types->count(r.type_b)) continue;
          c->rows.push_back(std::move(r));
        }
        return c;
      },
      [&](VectorCursor<learner::Relation>& c) {
        const learner::Relation& r = c.row();
        return unify_key(a0, c.key, r.key, r.type_a) &&
               (c.bound[1] || unify_atom(a0 + 1, r.type_a)) && unify_int64(a0 + 2, r.comp_a) &&
               (c.bound[3] || unify_atom(a0 + 3, r.type_b)) && unify_int64(a0 + 4, r.comp_b);
      });
}

// ---- placekb_learn/1 --------------------------------------------------------------

// placekb_learn(+Options): criterion(silhouette|bic) max_components(N) min_samples(N)
// seed(S) frame(map|surface) storage_components(N) force(Bool) replace(Bool)
// include_outside(Bool) report(-learn_report(Refit, Reused, Removed)); the defaults are
// learner::LearnOptions's. Integers outside their range raise domain_error(between(Lo, Hi), N);
// models that would be removed without replace(true) raise placekb_error naming them
// (learner/learn.h).
foreign_t pl_placekb_learn(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    enum {
      kCriterion,
      kMaxComponents,
      kMinSamples,
      kSeed,
      kFrame,
      kStorage,
      kForce,
      kReport,
      kReplace,
      kIncludeOutside
    };
    static const OptionNames names{"criterion", "max_components",     "min_samples", "seed",
                                   "frame",     "storage_components", "force",       "report",
                                   "replace",   "include_outside"};
    const OptionValues opt = read_options(a0, names);
    // The ranges of `placekb learn` (cli/validators.h).
    auto count = [&](int i, int lo, int hi) {
      return static_cast<int>(get_int_in(opt[i], lo, hi));
    };
    constexpr int kMaxK = 1000, kMaxInt = std::numeric_limits<int>::max();
    learner::LearnOptions o;
    if (opt.has(kCriterion)) {
      const std::string c = get_text(opt[kCriterion]);
      if (c != "silhouette" && c != "bic") throw_domain_error("placekb_criterion", opt[kCriterion]);
      o.criterion = learner::parse_criterion(c);
    }
    if (opt.has(kMaxComponents)) o.max_components = count(kMaxComponents, 1, kMaxK);
    if (opt.has(kMinSamples)) o.min_samples = count(kMinSamples, 1, kMaxInt);
    if (opt.has(kSeed)) o.seed = get_seed(opt[kSeed]);
    if (opt.has(kFrame)) {
      o.frame = get_text(opt[kFrame]);
      if (o.frame != "map" && o.frame != "surface")
        throw_domain_error("placekb_frame", opt[kFrame]);
    }
    if (opt.has(kStorage)) o.storage_components = count(kStorage, 0, kMaxK);
    if (opt.has(kForce)) o.force = get_bool(opt[kForce]);
    if (opt.has(kReplace)) o.replace = get_bool(opt[kReplace]);
    if (opt.has(kIncludeOutside)) o.include_outside = get_bool(opt[kIncludeOutside]);
    require_writable(*connection());
    // Episodes an older placekb ingested without placements get them first, as
    // `placekb learn` does (learner::learn reads placements only).
    reasoner::refresh_placements(current_store());
    learner::LearnReport r = learner::learn(current_store(), o);
    if (!opt.has(kReport)) return true;
    static const functor_t f_report = functor("learn_report", 3);
    return check(PL_unify_term(
        opt[kReport], PL_FUNCTOR, f_report, PL_INT64, static_cast<int64_t>(r.refit), PL_INT64,
        static_cast<int64_t>(r.reused), PL_INT64, static_cast<int64_t>(r.removed)));
  });
}

}  // namespace

void install_learn() {
  register_predicates({
      {"placekb_learn", 1, pl_placekb_learn, kDet},
      {"placement_component", 7, pl_placement_component, kNondet},
      {"placement_relation", 5, pl_placement_relation, kNondet},
  });
}

}  // namespace placekb::pl
