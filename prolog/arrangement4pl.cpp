// The arrangement model from Prolog (SPEC §8):
//   object_footprint(?Type, ?Footprint)       Footprint = circle(D) | box(L, W)
//   placement_seat(?Key, ?Index, ?seat(X, Y, Facing))   Key = key(K, H, C, T)
//   placement_order(+Options, -Types)
// Footprints and seats are read through learner/footprint.h and learner/arrangement.h.
#include <algorithm>
#include <set>

#include "db/aliases.h"
#include "learner/arrangement.h"
#include "learner/costmap.h"
#include "learner/footprint.h"
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"

namespace placekb::pl {

namespace {

bool is_bound(term_t t) {
  return !PL_is_variable(t);
}

bool unify_footprint(term_t t, const learner::Footprint& f) {
  static const functor_t f_circle = functor("circle", 1), f_box = functor("box", 2);
  if (f.shape == learner::Footprint::Shape::Circle) return unify_floats(t, f_circle, {f.length});
  return unify_floats(t, f_box, {f.length, f.width});
}

// ---- object_footprint/2 -------------------------------------------------------------

struct FootprintRow {
  std::string type;
  learner::Footprint f;
};
struct FootprintCursor : RowCursor<FootprintRow> {
  bool type_bound = false;
};

foreign_t pl_object_footprint(term_t a0, int, control_t ctx) {
  return nondet<FootprintCursor>(
      ctx,
      [&] {
        const db::Store& s = current_store();
        auto c = std::make_unique<FootprintCursor>();
        const auto table = learner::load_footprints(s);
        if (auto name = get_opt_type(a0)) {
          // A bound type: the stored VR type or the alias's types, each with its own row
          // or the fallback; a name nothing knows gets the fallback too (it is a type
          // the store has not seen, which still has a size).
          c->type_bound = true;
          auto types = db::resolve_type(s, *name);
          if (types.empty()) types.push_back(*name);
          for (const auto& t : types) c->rows.push_back({t, learner::footprint_of(table, t)});
          return c;
        }
        for (const auto& [t, f] : table) c->rows.push_back({t, f});
        return c;
      },
      [&](FootprintCursor& c) {
        const FootprintRow& r = c.row();
        return (c.type_bound || unify_atom(a0, r.type)) && unify_footprint(a0 + 1, r.f);
      });
}

// ---- placement_seat/3 -----------------------------------------------------------------

struct SeatRow {
  learner::Key key;
  int index;
  learner::Seat seat;
};
struct SeatCursor : RowCursor<SeatRow> {
  bool key_bound = false;
};

foreign_t pl_placement_seat(term_t a0, int, control_t ctx) {
  return nondet<SeatCursor>(
      ctx,
      [&] {
        static const atom_t a_key = atom("key");
        const db::Store& s = current_store();
        auto c = std::make_unique<SeatCursor>();
        std::optional<std::string> part[4];
        if (is_bound(a0)) {
          atom_t name;
          size_t arity;
          if (!PL_get_name_arity(a0, &name, &arity) || name != a_key || arity != 4)
            throw_type_error("placement_key", a0);
          for (size_t i = 0; i < 4; ++i) part[i] = get_opt_text(get_arg(i + 1, a0));
        }
        std::optional<int64_t> idx;
        if (is_bound(a0 + 1)) idx = get_int64(a0 + 1);
        for (const auto& key : learner::arrangement_keys(s)) {
          const std::string* v[] = {&key.kitchen, &key.human, &key.context, &key.table};
          bool ok = true;
          for (size_t i = 0; i < 4; ++i) ok = ok && (!part[i] || *part[i] == *v[i]);
          if (!ok) continue;
          auto a = learner::load_arrangement(s, key);
          if (!a) continue;
          for (size_t i = 0; i < a->seats.size(); ++i)
            if (!idx || static_cast<int64_t>(i) == *idx)
              c->rows.push_back({key, static_cast<int>(i), a->seats[i]});
        }
        return c;
      },
      [&](SeatCursor& c) {
        static const functor_t f_key = functor("key", 4), f_seat = functor("seat", 3);
        const SeatRow& r = c.row();
        term_t k = PL_new_term_ref();
        check(PL_unify_functor(k, f_key));
        const std::string* v[] = {&r.key.kitchen, &r.key.human, &r.key.context, &r.key.table};
        for (size_t i = 0; i < 4; ++i)
          if (!unify_atom(get_arg(i + 1, k), *v[i])) return false;
        return check(PL_unify(a0, k)) && unify_int64(a0 + 1, r.index) &&
               unify_floats(a0 + 2, f_seat, {r.seat.x, r.seat.y, r.seat.facing});
      });
}

// ---- placement_order/2 ----------------------------------------------------------------

// placement_order(+Options, -Types): options kitchen/human/context/table as for
// placement_costmap/3; objects(Names) sorts those names (aliases such as bowl) by the
// rank of the types they stand for instead (names without a rank last, in their order).
foreign_t pl_placement_order(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&]() -> bool {
    enum { kKitchen, kHuman, kContext, kTable, kObjects };
    static const OptionNames names{"kitchen", "human", "context", "table", "objects"};
    const OptionValues opt = read_options(a0, names);
    learner::KeyFilter f;
    if (opt.has(kKitchen)) f.kitchen = get_text(opt[kKitchen]);
    if (opt.has(kHuman)) f.human = get_text(opt[kHuman]);
    if (opt.has(kContext)) f.context = get_text(opt[kContext]);
    if (opt.has(kTable)) f.table = get_text(opt[kTable]);
    const db::Store& s = current_store();
    const learner::Key key = learner::resolve_key(s, f);
    std::vector<std::string> order;
    try {
      order = learner::placement_order(s, key);
    } catch (const Error& e) {
      if (e.kind() != Error::Kind::NotFound) throw;
      static const functor_t f_key = functor("key", 4);
      term_t k = PL_new_term_ref();
      check(PL_unify_functor(k, f_key));
      const std::string* v[] = {&key.kitchen, &key.human, &key.context, &key.table};
      for (size_t i = 0; i < 4; ++i) unify_atom(get_arg(i + 1, k), *v[i]);
      throw_existence_error("placekb_episodes", k, e.what());
    }
    if (opt.has(kObjects)) {
      std::vector<std::pair<size_t, std::string>> ranked;
      size_t i = 0;
      for_each_element(opt[kObjects], [&](term_t e) {
        const std::string name = get_type(e);
        size_t rank = order.size() + i++;
        for (const auto& t : db::resolve_type(s, name)) {
          auto it = std::find(order.begin(), order.end(), t);
          if (it != order.end()) rank = std::min(rank, static_cast<size_t>(it - order.begin()));
        }
        ranked.push_back({rank, name});
      });
      std::stable_sort(ranked.begin(), ranked.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      order.clear();
      for (auto& [_, n] : ranked) order.push_back(n);
    }
    term_t list = PL_new_term_ref(), head = PL_new_term_ref();
    PL_put_nil(list);
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
      check(PL_put_chars(head, PL_ATOM | REP_UTF8, it->size(), it->data()));
      check(PL_cons_list(list, head, list));
    }
    return check(PL_unify(a0 + 1, list));
  });
}

}  // namespace

void install_arrangement() {
  register_predicates({
      {"object_footprint", 2, pl_object_footprint, kNondet},
      {"placement_seat", 3, pl_placement_seat, kNondet},
      {"placement_order", 2, pl_placement_order, kDet},
  });
}

}  // namespace placekb::pl
