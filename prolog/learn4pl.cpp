// Foreign predicates for learned placement models (SPEC §6), registered in module
// placekb by placekb_install_learn():
//   placekb_learn(+Options)
//   placement_component(?Key, ?Role, ?Index, ?Weight, ?mean(X,Y), ?cov(XX,XY,YY), ?yaw(Mu,Kappa))
//   placement_relation(?Key, ?TypeA, ?CompA, ?TypeB, ?CompB)
// Key is key(Kitchen, Human, Context, Table, Type). For placement_relation the Type of
// Key is TypeA (so a component and its relations share one Key term); key/4 without the
// type is accepted too. Type arguments go through aliases (spoon -> SpoonSoup, ...).
#include <fmt/format.h>

#include <set>

#include "learner/learn.h"
#include "prolog/pl_support.h"
#include "reasoner/aliases.h"

namespace {

using namespace placekb;
using namespace placekb::pl;

bool is_bound(term_t t) {
  return !PL_is_variable(t);
}

// The bound parts of a key(K, H, C, T[, Type]) argument; an unbound Key binds nothing.
struct KeyPattern {
  std::optional<std::string> kitchen, human, context, table, type;
  bool bound = false;
  int arity = 5;
};

KeyPattern get_key(term_t t) {
  KeyPattern k;
  if (!is_bound(t)) return k;
  atom_t name;
  size_t arity;
  if (!PL_get_name_arity(t, &name, &arity) || std::string_view(PL_atom_chars(name)) != "key" ||
      (arity != 4 && arity != 5))
    throw_type_error("placement_key", t);
  k.bound = true;
  k.arity = static_cast<int>(arity);
  term_t a = PL_new_term_ref();
  std::optional<std::string>* parts[] = {&k.kitchen, &k.human, &k.context, &k.table};
  for (int i = 0; i < 4; ++i) {
    check(PL_get_arg(static_cast<size_t>(i + 1), t, a));
    *parts[i] = get_opt_text(a);
  }
  if (arity == 5) {
    check(PL_get_arg(5, t, a));
    k.type = get_opt_type(a);
  }
  return k;
}

// VR types a bound type name stands for; nullopt = any type; empty set = none.
std::optional<std::set<std::string>> type_set(const db::Store& s,
                                              const std::optional<std::string>& name) {
  if (!name) return std::nullopt;
  auto v = reasoner::resolve_type(s, *name);
  return std::set<std::string>(v.begin(), v.end());
}

// Unifies the key argument with a stored key. Bound type arguments were matched through
// aliases already and are not unified again (key(_,_,_,_,spoon) matches SpoonSoup).
bool unify_key(term_t t, const KeyPattern& pat, const learner::Key& key, const std::string& type) {
  if (!pat.bound) {
    term_t args = PL_new_term_refs(5);
    if (!unify_atom(args, key.kitchen) || !unify_atom(args + 1, key.human) ||
        !unify_atom(args + 2, key.context) || !unify_atom(args + 3, key.table) ||
        !unify_atom(args + 4, type))
      return false;
    term_t c = PL_new_term_ref();
    check(PL_cons_functor_v(c, PL_new_functor(PL_new_atom("key"), 5), args));
    return check(PL_unify(t, c));
  }
  term_t a = PL_new_term_ref();
  const std::string* vals[] = {&key.kitchen, &key.human, &key.context, &key.table};
  for (int i = 0; i < 4; ++i) {
    check(PL_get_arg(static_cast<size_t>(i + 1), t, a));
    if (!unify_atom(a, *vals[i])) return false;
  }
  if (pat.arity == 5 && !pat.type) {
    check(PL_get_arg(5, t, a));
    return unify_atom(a, type);
  }
  return true;
}

bool unify_functor(term_t t, const char* name, std::initializer_list<double> values) {
  term_t args = PL_new_term_refs(static_cast<int>(values.size()));
  int i = 0;
  for (double v : values)
    if (!check(PL_put_float(args + i++, v))) return false;
  term_t c = PL_new_term_ref();
  check(PL_cons_functor_v(c, PL_new_functor(PL_new_atom(name), values.size()), args));
  return check(PL_unify(t, c));
}

template <class Row>
struct VectorCursor : RowCursor<Row> {
  KeyPattern key;
  std::array<bool, 7> bound{};
};

// ---- placement_component/7 --------------------------------------------------------

struct ComponentRow {
  learner::Key key;
  std::string type, role;
  int64_t idx;
  double weight, mx, my, cxx, cxy, cyy, mu, kappa;
};

foreign_t pl_placement_component(term_t a0, int, control_t ctx) {
  return nondet<VectorCursor<ComponentRow>>(
      ctx,
      [&] {
        const db::Store& s = current_store();
        auto c = std::make_unique<VectorCursor<ComponentRow>>();
        c->key = get_key(a0);
        auto role = get_opt_text(a0 + 1);
        if (role) learner::parse_role(*role);  // domain_error for anything else
        std::optional<int64_t> idx;
        if (is_bound(a0 + 2)) idx = get_int64(a0 + 2);
        auto types = type_set(s, c->key.type);
        auto q = s.prepare(
            "SELECT m.kitchen, m.human, m.context, m.table_name, m.type, m.role, c.idx, c.weight, "
            "c.mean_x, c.mean_y, c.cov_xx, c.cov_xy, c.cov_yy, c.yaw_mu, c.yaw_kappa "
            "FROM models m JOIN model_components c ON c.model_pk = m.pk "
            "WHERE (?1 IS NULL OR m.kitchen = ?1) AND (?2 IS NULL OR m.human = ?2) "
            "AND (?3 IS NULL OR m.context = ?3) AND (?4 IS NULL OR m.table_name = ?4) "
            "AND (?5 IS NULL OR m.role = ?5) AND (?6 IS NULL OR c.idx = ?6) "
            "ORDER BY m.kitchen, m.human, m.context, m.table_name, m.type, m.role, c.idx");
        q.bind_all(c->key.kitchen, c->key.human, c->key.context, c->key.table, role, idx);
        while (q.step()) {
          ComponentRow r{{q.text(0), q.text(1), q.text(2), q.text(3)},
                         q.text(4),
                         q.text(5),
                         q.int64(6),
                         q.real(7),
                         q.real(8),
                         q.real(9),
                         q.real(10),
                         q.real(11),
                         q.real(12),
                         q.real(13),
                         q.real(14)};
          if (types && !types->count(r.type)) continue;
          c->rows.push_back(std::move(r));
        }
        return c;
      },
      [&](VectorCursor<ComponentRow>& c) {
        const ComponentRow& r = c.row();
        return unify_key(a0, c.key, r.key, r.type) && unify_atom(a0 + 1, r.role) &&
               unify_int64(a0 + 2, r.idx) && unify_float(a0 + 3, r.weight) &&
               unify_functor(a0 + 4, "mean", {r.mx, r.my}) &&
               unify_functor(a0 + 5, "cov", {r.cxx, r.cxy, r.cyy}) &&
               unify_functor(a0 + 6, "yaw", {r.mu, r.kappa});
      });
}

// ---- placement_relation/5 ---------------------------------------------------------

struct RelationRow {
  learner::Key key;
  std::string type_a;
  int64_t comp_a;
  std::string type_b;
  int64_t comp_b;
};

foreign_t pl_placement_relation(term_t a0, int, control_t ctx) {
  return nondet<VectorCursor<RelationRow>>(
      ctx,
      [&] {
        const db::Store& s = current_store();
        auto c = std::make_unique<VectorCursor<RelationRow>>();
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
        auto q = s.prepare(
            "SELECT kitchen, human, context, table_name, type_a, comp_a, type_b, comp_b "
            "FROM model_relations "
            "WHERE (?1 IS NULL OR kitchen = ?1) AND (?2 IS NULL OR human = ?2) "
            "AND (?3 IS NULL OR context = ?3) AND (?4 IS NULL OR table_name = ?4) "
            "AND (?5 IS NULL OR comp_a = ?5) AND (?6 IS NULL OR comp_b = ?6) "
            "ORDER BY kitchen, human, context, table_name, type_a, comp_a, type_b");
        q.bind_all(c->key.kitchen, c->key.human, c->key.context, c->key.table, ca, cb);
        while (q.step()) {
          RelationRow r{{q.text(0), q.text(1), q.text(2), q.text(3)},
                        q.text(4),
                        q.int64(5),
                        q.text(6),
                        q.int64(7)};
          if (key_types && !key_types->count(r.type_a)) continue;
          if (a_types && !a_types->count(r.type_a)) continue;
          if (b_types && !b_types->count(r.type_b)) continue;
          c->rows.push_back(std::move(r));
        }
        return c;
      },
      [&](VectorCursor<RelationRow>& c) {
        const RelationRow& r = c.row();
        return unify_key(a0, c.key, r.key, r.type_a) &&
               (c.bound[1] || unify_atom(a0 + 1, r.type_a)) && unify_int64(a0 + 2, r.comp_a) &&
               (c.bound[3] || unify_atom(a0 + 3, r.type_b)) && unify_int64(a0 + 4, r.comp_b);
      });
}

// ---- placekb_learn/1 --------------------------------------------------------------

// Options: criterion(silhouette|bic) max_components(N) min_samples(N) seed(S)
// frame(map|surface) storage_components(N) force(Bool) report(-learn_report(Refit,
// Reused, Removed)). Unknown options are ignored, as library(option) does.
foreign_t pl_placekb_learn(term_t a0, int, control_t) {
  return guarded([&]() -> bool {
    learner::LearnOptions o;
    std::optional<term_t> report;
    // A cyclic or partial options list would make the walk below loop forever (and a
    // foreign loop cannot be interrupted): only a proper list is accepted.
    if (PL_skip_list(a0, 0, nullptr) != PL_LIST) throw_type_error("list", a0);
    term_t list = PL_copy_term_ref(a0), head = PL_new_term_ref(), arg = PL_new_term_ref();
    while (PL_get_list(list, head, list)) {
      atom_t name;
      size_t arity;
      if (!PL_get_name_arity(head, &name, &arity) || arity != 1) continue;
      std::string_view n = PL_atom_chars(name);
      check(PL_get_arg(1, head, arg));
      auto count = [&](int lo) {
        int64_t v = get_int64(arg);
        if (v < lo) throw_domain_error(lo > 0 ? "positive_integer" : "nonneg", arg);
        return static_cast<int>(v);
      };
      if (n == "criterion") {
        std::string c = get_text(arg);
        if (c != "silhouette" && c != "bic") throw_domain_error("placekb_criterion", arg);
        o.criterion = learner::parse_criterion(c);
      } else if (n == "max_components") {
        o.max_components = count(1);
      } else if (n == "min_samples") {
        o.min_samples = count(1);
      } else if (n == "seed") {
        o.seed = static_cast<uint64_t>(get_int64(arg));
      } else if (n == "frame") {
        o.frame = get_text(arg);
        if (o.frame != "map" && o.frame != "surface") throw_domain_error("placekb_frame", arg);
      } else if (n == "storage_components") {
        o.storage_components = count(0);
      } else if (n == "force") {
        o.force = get_bool(arg);
      } else if (n == "report") {
        report = PL_copy_term_ref(arg);
      }
    }
    if (!PL_get_nil(list)) throw_type_error("list", a0);
    learner::LearnReport r = learner::learn(current_store(), o);
    if (!report) return true;
    return check(PL_unify_term(*report, PL_FUNCTOR, PL_new_functor(PL_new_atom("learn_report"), 3),
                               PL_INT64, static_cast<int64_t>(r.refit), PL_INT64,
                               static_cast<int64_t>(r.reused), PL_INT64,
                               static_cast<int64_t>(r.removed)));
  });
}

}  // namespace

extern "C" void placekb_install_learn() {
  auto reg = [](const char* name, int arity, pl_function_t f, int flags) {
    PL_register_foreign_in_module("placekb", name, arity, f, flags);
  };
  reg("placekb_learn", 1, reinterpret_cast<pl_function_t>(pl_placekb_learn), PL_FA_VARARGS);
  reg("placement_component", 7, reinterpret_cast<pl_function_t>(pl_placement_component),
      PL_FA_VARARGS | PL_FA_NONDETERMINISTIC);
  reg("placement_relation", 5, reinterpret_cast<pl_function_t>(pl_placement_relation),
      PL_FA_VARARGS | PL_FA_NONDETERMINISTIC);
}
