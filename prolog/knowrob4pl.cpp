// The KnowRob / knowrob_robcog queries of SPEC §6 (ep_inst/1 ... actor_traj/6) and
// placement/6, over the reasoner's cursors (reasoner/query.h, reasoner/placements.h).
//
// placement/6 lives here rather than with the learned knowledge (learn4pl.cpp): it reads
// the placements extracted from the episode logs (what the thesis's KnowRob CSV queries
// returned, SPEC §3), not anything learned, and it follows this file's conventions: bound
// arguments are matched in the query and not unified again, missing values are 'NIL'.
//
// Each nondeterministic predicate holds its cursor together with the connection it reads
// from (destroyed after the cursor) and which of its arguments were bound on entry
// (pushed into SQL, so not unified again: a bound knowrob:'Bowl' matched class Bowl in
// SQL).
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdlib>

#include "db/ontology.h"
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"
#include "reasoner/join.h"
#include "reasoner/placements.h"
#include "reasoner/query.h"

namespace placekb::pl {

namespace {

// Columns whose values repeat from row to row (episode, type) go through an AtomCache,
// which saves the atom-table lookup of PL_unify_chars when the text is the previous
// row's.
struct AtomCache {
  AtomCache() = default;
  AtomCache(const AtomCache&) = delete;
  AtomCache& operator=(const AtomCache&) = delete;
  ~AtomCache() {
    if (cached) PL_unregister_atom(cached);
  }
  bool unify(term_t t, std::string_view s) {
    if (!cached || s != text) {
      atom_t a = PL_new_atom_mbchars(REP_UTF8, s.size(), s.data());
      if (!a) throw Raised{};
      if (cached) PL_unregister_atom(cached);
      cached = a;  // PL_new_atom_* returns a registered reference
      text.assign(s);
    }
    return check(PL_unify_atom(t, cached));
  }
  std::string text;
  atom_t cached = 0;
};

// A cursor with its connection (destroyed after the cursor) and the arguments bound on
// entry.

template <class C>
struct Held {
  template <class... F>
  explicit Held(std::shared_ptr<Connection> c, const F&... filter)
      : conn(std::move(c)), cursor(conn->session, filter...) {}
  bool next() { return cursor.next(); }
  std::shared_ptr<Connection> conn;
  C cursor;
  std::array<bool, 6> bound{};
  std::array<AtomCache, 2> cache;  // [0] episode, [1] type or class
};

bool bound(term_t t) {
  return !PL_is_variable(t);
}

template <class C, class F>
std::unique_ptr<Held<C>> hold(const F& filter, term_t a0, int arity) {
  auto h = std::make_unique<Held<C>>(connection(), filter);
  for (int i = 0; i < arity && i < 6; ++i) h->bound[i] = bound(a0 + i);
  return h;
}

// Unifies t with text unless it was bound on entry.
bool out_atom(const std::array<bool, 6>& b, term_t a0, int i, std::string_view s) {
  return b[i] || unify_atom(a0 + i, s);
}
bool out_atom(const std::array<bool, 6>& b, term_t a0, int i, std::string_view s,
              AtomCache& cache) {
  return b[i] || cache.unify(a0 + i, s);
}

// ---- names (SPEC §9) -------------------------------------------------------------------

const functor_t& colon_functor() {
  static const functor_t f = functor(":", 2);
  return f;
}

// The local part of an IRI ("...#X" or ".../X"); other text unchanged.
std::string strip_iri(std::string text) {
  if (text.find("://") == std::string::npos) return text;
  return std::string(db::iri_local_name(text));
}

// An instance, event or episode name: an atom or string (a full IRI gives its local
// name), or Prefix:Local (log:'Bowl_10xN6').
std::string get_name(term_t t) {
  if (PL_is_functor(t, colon_functor())) {
    term_t prefix = get_arg(1, t);
    if (!PL_is_atom(prefix)) throw_type_error("atom", prefix);
    return strip_iri(get_text(get_arg(2, t)));
  }
  return strip_iri(get_text(t));
}
std::optional<std::string> get_opt_name(term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  return get_name(t);
}

// The IRI Prefix:Local stands for, through the store's namespaces; "Prefix:Local" itself
// when the prefix is unknown (an IRI no stored class has).
std::string expand(const db::Store& store, const std::string& prefix, const std::string& local) {
  auto ns = db::namespace_of(store, prefix);
  return ns ? *ns + local : prefix + ":" + local;
}

// A type argument: a plain atom (by local name), Prefix:Local or a full IRI (exactly
// that IRI), 'prefix:Local' in one atom as Prefix:Local when the prefix is known.
reasoner::TypeRef get_class(const db::Store& store, term_t t) {
  if (PL_is_functor(t, colon_functor())) {
    term_t prefix = get_arg(1, t);
    if (!PL_is_atom(prefix)) throw_type_error("atom", prefix);
    std::string local = get_text(get_arg(2, t));
    if (local.find("://") != std::string::npos) return reasoner::TypeRef(local);
    return reasoner::TypeRef::of(expand(store, get_text(prefix), local), local);
  }
  require_bound(t);
  if (!PL_is_atom(t) && !PL_is_string(t)) throw_type_error("type_name", t);
  std::string text = get_text(t);
  if (text.find("://") != std::string::npos) return reasoner::TypeRef(text);
  if (auto colon = text.find(':'); colon != std::string::npos) {
    std::string prefix = text.substr(0, colon), local = text.substr(colon + 1);
    if (auto ns = db::namespace_of(store, prefix)) return reasoner::TypeRef::of(*ns + local, local);
    return reasoner::TypeRef::of({}, local);
  }
  return reasoner::TypeRef::of({}, text);
}
std::optional<reasoner::TypeRef> get_opt_class(const db::Store& store, term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  return get_class(store, t);
}

// A time: a number, or a KnowRob timepoint name ('timepoint_40.054924', log:'timepoint_..'
// or the full IRI). type_error(number, T) otherwise.
std::optional<double> timepoint_seconds(std::string_view text) {
  text = db::iri_local_name(text);
  constexpr std::string_view kTp = "timepoint_";
  if (text.substr(0, kTp.size()) != kTp) return std::nullopt;
  text.remove_prefix(kTp.size());
  if (text.empty()) return std::nullopt;
  std::string digits(text);
  char* end = nullptr;
  double d = std::strtod(digits.c_str(), &end);
  if (end != digits.c_str() + digits.size() || !std::isfinite(d)) return std::nullopt;
  return d;
}
double get_time(term_t t) {
  if (PL_is_number(t)) return get_number(t);
  term_t text = t;
  if (PL_is_functor(t, colon_functor())) text = get_arg(2, t);
  char* chars = nullptr;
  size_t len = 0;
  if (PL_get_nchars(text, &len, &chars, CVT_ATOM | CVT_STRING | REP_UTF8)) {
    if (auto d = timepoint_seconds(std::string_view(chars, len))) return *d;
  }
  return get_number(t);  // raises instantiation_error or type_error(number, T)
}
std::optional<double> get_opt_time(term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  return get_time(t);
}

// ---- KnowRob-style queries -----------------------------------------------------------

// ep_inst(?Episode)
foreign_t pl_ep_inst(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EpisodeCursor>;
  return nondet<H>(
      ctx, [&] { return hold<reasoner::EpisodeCursor>(get_opt_name(a0), a0, arity); },
      [&](H& h) { return out_atom(h.bound, a0, 0, h.cursor.name()); });
}

// ep_tag(?Episode, ?Tag): Tag is the episode's name (knowrob:experiment, u_0).
foreign_t pl_ep_tag(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EpisodeCursor>;
  return nondet<H>(
      ctx,
      [&] {
        auto ep = get_opt_name(a0);
        auto tag = get_opt_text(a0 + 1);
        auto h = std::make_unique<H>(connection(), ep, tag);
        for (int i = 0; i < arity; ++i) h->bound[i] = bound(a0 + i);
        return h;
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.name()) &&
               out_atom(h.bound, a0, 1, h.cursor.name());
      });
}

// ep_start_end_time(?Episode, ?Start, ?End)
foreign_t pl_ep_start_end_time(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EpisodeCursor>;
  return nondet<H>(
      ctx,
      [&] {
        get_opt_time(a0 + 1);  // type check
        get_opt_time(a0 + 2);
        return hold<reasoner::EpisodeCursor>(get_opt_name(a0), a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.name()) &&
               unify_opt_float(a0 + 1, h.cursor.start()) && unify_opt_float(a0 + 2, h.cursor.end());
      });
}

// u_occurs(?Episode, ?Event, ?Start, ?End) and u_occurs(?Episode, ?Event, ?Type, ?Start, ?End)
foreign_t pl_u_occurs(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EventCursor>;
  const int ti = arity == 5 ? 2 : -1;  // type argument
  const int si = arity == 5 ? 3 : 2;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::EventFilter f;
        f.episode = get_opt_name(a0);
        f.event = get_opt_name(a0 + 1);
        if (ti >= 0) f.type = get_opt_class(current_store(), a0 + ti);
        f.start = get_opt_time(a0 + si);
        f.end = get_opt_time(a0 + si + 1);
        return hold<reasoner::EventCursor>(f, a0, arity);
      },
      [&](H& h) {
        const auto& c = h.cursor;
        return out_atom(h.bound, a0, 0, c.episode(), h.cache[0]) &&
               out_atom(h.bound, a0, 1, c.name()) &&
               (ti < 0 || out_atom(h.bound, a0, ti, c.type(), h.cache[1])) &&
               unify_opt_float(a0 + si, c.start()) && unify_opt_float(a0 + si + 1, c.end());
      });
}

// u_task_context(?Event, ?TaskContext)
foreign_t pl_u_task_context(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EventCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::EventFilter f;
        f.event = get_opt_name(a0);
        f.task_context = get_opt_text(a0 + 1);
        f.with_task_context = true;
        f.include_experiment = true;
        return hold<reasoner::EventCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.name()) &&
               out_atom(h.bound, a0, 1, h.cursor.task_context());
      });
}

// event_type(?Event, ?Type)
foreign_t pl_event_type(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::TypeCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::TypeFilter f;
        f.instance = get_opt_name(a0);
        f.type = get_opt_class(current_store(), a0 + 1);
        f.entities = false;
        return hold<reasoner::TypeCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.instance()) &&
               out_atom(h.bound, a0, 1, h.cursor.type(), h.cache[1]);
      });
}

using TypeRows = std::vector<std::pair<std::string, std::string>>;

// obj_type(-Instance, +Type)'s answers (Connection::type_answers): read through TypeCursor
// once per class and store snapshot, then stepped in memory.
std::shared_ptr<const TypeRows> type_answers(Connection& conn, const reasoner::TypeRef& type) {
  auto& cache = conn.type_answers;
  const db::ChangeStamp now = conn.store.change_stamp();
  if (!(cache.stamp == now)) {
    cache.by_class.clear();
    cache.stamp = now;
  }
  auto& slot = cache.by_class[type.iri.empty() ? type.local : type.iri];
  if (!slot) {
    reasoner::TypeFilter f;
    f.type = type;
    reasoner::TypeCursor c(conn.session, f);
    auto rows = std::make_shared<TypeRows>();
    while (c.next()) rows->emplace_back(c.instance(), c.type());
    slot = std::move(rows);
  }
  return slot;
}

// obj_type/2's cursor: the in-memory answers of a class when only the type is given,
// otherwise a TypeCursor.
struct ObjTypeCursor {
  std::unique_ptr<Held<reasoner::TypeCursor>> sql;
  std::shared_ptr<const TypeRows> rows;  // shared with the cache, which a change may drop
  size_t i = 0;
  bool first = true;
  AtomCache type;
  bool next() {
    if (sql) return sql->next();
    if (first) {
      first = false;
      return !rows->empty();
    }
    return ++i < rows->size();
  }
};

// obj_type(?Instance, ?Type)
foreign_t pl_obj_type(term_t a0, int arity, control_t ctx) {
  return nondet<ObjTypeCursor>(
      ctx,
      [&] {
        auto c = std::make_unique<ObjTypeCursor>();
        auto type = get_opt_class(current_store(), a0 + 1);
        if (type && PL_is_variable(a0)) {
          c->rows = type_answers(*connection(), *type);
        } else {
          reasoner::TypeFilter f;
          f.instance = get_opt_name(a0);
          f.type = std::move(type);
          c->sql = hold<reasoner::TypeCursor>(f, a0, arity);
        }
        return c;
      },
      [&](ObjTypeCursor& c) {
        if (!c.sql) return unify_atom(a0, (*c.rows)[c.i].first);  // the type is bound
        auto& h = *c.sql;
        return out_atom(h.bound, a0, 0, h.cursor.instance()) &&
               out_atom(h.bound, a0, 1, h.cursor.type(), h.cache[1]);
      });
}

// Participant predicates: (?Event, ?Entity) or (?Event, ?EntityClass).
template <reasoner::Role R, bool ByClass>
foreign_t pl_participant(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::ParticipantCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::ParticipantFilter f;
        f.role = R;
        f.event = get_opt_name(a0);
        if (ByClass) {
          f.classes_only = true;
          f.entity_class = get_opt_class(current_store(), a0 + 1);
        } else {
          f.entity = get_opt_name(a0 + 1);
        }
        return hold<reasoner::ParticipantCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.event()) &&
               (ByClass ? out_atom(h.bound, a0, 1, h.cursor.entity_class(), h.cache[1])
                        : out_atom(h.bound, a0, 1, h.cursor.entity()));
      });
}

// objects_in_contact(?Event, ?A, ?B)
foreign_t pl_objects_in_contact(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::ContactCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::ContactFilter f;
        f.event = get_opt_name(a0);
        f.a = get_opt_name(a0 + 1);
        f.b = get_opt_name(a0 + 2);
        return hold<reasoner::ContactCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.event()) &&
               out_atom(h.bound, a0, 1, h.cursor.a()) && out_atom(h.bound, a0, 2, h.cursor.b());
      });
}

// in_contact(?Event, ?TypeA, ?TypeB), knowrob_sim_games's: the classes of two objects
// in contact.
foreign_t pl_in_contact(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::ContactCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::ContactFilter f;
        f.event = get_opt_name(a0);
        f.a_type = get_opt_class(current_store(), a0 + 1);
        f.b_type = get_opt_class(current_store(), a0 + 2);
        return hold<reasoner::ContactCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.event()) &&
               out_atom(h.bound, a0, 1, h.cursor.a_class()) &&
               out_atom(h.bound, a0, 2, h.cursor.b_class());
      });
}

// owl_subclass_of(?Sub, ?Super)
foreign_t pl_owl_subclass_of(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::SubclassCursor>;
  return nondet<H>(
      ctx,
      [&] {
        const auto& conn = connection();
        auto sub = get_opt_class(conn->store, a0);
        auto super = get_opt_class(conn->store, a0 + 1);
        if (!sub && !super) throw_instantiation_error();
        auto h = std::make_unique<H>(conn, sub, super);
        for (int i = 0; i < arity; ++i) h->bound[i] = bound(a0 + i);
        return h;
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.sub()) &&
               out_atom(h.bound, a0, 1, h.cursor.super());
      });
}

// A triple's subject, predicate or resource object: an IRI atom, a blank node, or
// Prefix:Local expanded through the store's namespaces.
std::optional<std::string> get_opt_resource(const db::Store& store, term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  if (PL_is_functor(t, colon_functor())) {
    term_t prefix = get_arg(1, t);
    if (!PL_is_atom(prefix)) throw_type_error("atom", prefix);
    return expand(store, get_text(prefix), get_text(get_arg(2, t)));
  }
  if (!PL_is_atom(t)) throw_type_error("atom", t);
  return get_text(t);
}

// '$placekb_triple'(?Graph, ?S, ?P, ?O): O is an atom (IRI or blank node) or
// literal(type(Type, Text)), literal(lang(Lang, Text)), literal(Text).
foreign_t pl_triple(term_t a0, int, control_t ctx) {
  using H = Held<reasoner::TripleCursor>;
  return nondet<H>(
      ctx,
      [&] {
        const auto& conn = connection();
        reasoner::TripleFilter f;
        f.graph = get_opt_text(a0);
        f.s = get_opt_resource(conn->store, a0 + 1);
        f.p = get_opt_resource(conn->store, a0 + 2);
        if (!PL_is_variable(a0 + 3)) {
          if (PL_is_atom(a0 + 3) || PL_is_functor(a0 + 3, colon_functor())) {
            f.o = get_opt_resource(conn->store, a0 + 3);
            f.o_is_resource = true;
          }
        }
        auto h = std::make_unique<H>(conn, f);
        for (int i = 0; i < 3; ++i) h->bound[i] = bound(a0 + i);
        h->bound[3] = f.o.has_value();
        return h;
      },
      [&](H& h) {
        static const functor_t f_literal = functor("literal", 1), f_type = functor("type", 2),
                               f_lang = functor("lang", 2);
        const auto& c = h.cursor;
        if (!(h.bound[0] || unify_atom(a0, c.graph())) || !out_atom(h.bound, a0, 1, c.s()) ||
            !out_atom(h.bound, a0, 2, c.p())) {
          return false;
        }
        if (h.bound[3]) return true;
        if (!c.literal()) return unify_atom(a0 + 3, c.o());
        term_t lit = PL_new_term_ref(), inner = PL_new_term_ref(), text = PL_new_term_ref();
        if (!unify_atom(text, c.o())) return false;
        if (!c.o_type().empty() || !c.o_lang().empty()) {
          term_t tag = PL_new_term_ref();
          const bool typed = !c.o_type().empty();
          if (!unify_atom(tag, typed ? c.o_type() : c.o_lang())) return false;
          if (!check(PL_cons_functor(inner, typed ? f_type : f_lang, tag, text))) return false;
        } else {
          if (!check(PL_put_term(inner, text))) return false;
        }
        if (!check(PL_cons_functor(lit, f_literal, inner))) return false;
        return check(PL_unify(a0 + 3, lit));
      });
}

// supported_by(?Object, ?Surface, ?Start, ?End)
foreign_t pl_supported_by(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::SupportCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::SupportFilter f;
        f.object = get_opt_text(a0);
        f.surface = get_opt_text(a0 + 1);
        f.start = get_opt_number(a0 + 2);
        f.end = get_opt_number(a0 + 3);
        return hold<reasoner::SupportCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.object()) &&
               out_atom(h.bound, a0, 1, h.cursor.surface()) &&
               unify_opt_float(a0 + 2, h.cursor.start()) && unify_opt_float(a0 + 3, h.cursor.end());
      });
}

// '$placekb_join'(+Goals): a conjunction of KnowRob predicates as one SQL join
// (reasoner/join.h); placekb.pl's goal expansion decides which conjunctions qualify.
struct JoinHeld {
  std::shared_ptr<Connection> conn;
  std::optional<reasoner::JoinCursor> cursor;
  std::vector<std::pair<int, int>> var_pos;  // by variable id: (goal, argument) of its first use
  AtomCache cache;
  bool next() { return cursor->next(); }
};

reasoner::JoinGoal::Kind join_kind(atom_t name, size_t arity, std::string& op) {
  using K = reasoner::JoinGoal::Kind;
  const char* n = PL_atom_chars(name);
  std::string_view v(n ? n : "");
  if (v == "u_occurs" && (arity == 4 || arity == 5)) return K::Occurs;
  if ((v == "event_type" || v == "obj_type") && arity == 2) return K::EventType;
  if (v == "acted_on" && arity == 2) return K::ActedOn;
  if ((v == "object_acted_on" || v == "u_acted_on") && arity == 2) return K::ObjectActedOn;
  if (arity == 2 && (v == "<" || v == "=<" || v == ">" || v == ">=" || v == "=:=" || v == "=\\=")) {
    op.assign(v);
    return K::Compare;
  }
  throw Error(Error::Kind::InvalidArgument,
              fmt::format("not a placekb join goal: {}/{}", v, arity));
}

// What argument i of a goal of kind k holds when it is bound.
enum class ArgKind { Name, Type, Time, Number };
ArgKind join_arg_kind(reasoner::JoinGoal::Kind k, size_t arity, size_t i) {
  using K = reasoner::JoinGoal::Kind;
  switch (k) {
    case K::Occurs:
      if (i < 2) return ArgKind::Name;
      if (arity == 5 && i == 2) return ArgKind::Type;
      return ArgKind::Time;
    case K::EventType:
    case K::ActedOn:
      return i == 0 ? ArgKind::Name : ArgKind::Type;
    case K::ObjectActedOn:
      return ArgKind::Name;
    case K::Compare:
      return ArgKind::Number;
  }
  return ArgKind::Name;
}

foreign_t pl_join(term_t a0, int, control_t ctx) {
  return nondet<JoinHeld>(
      ctx,
      [&] {
        auto h = std::make_unique<JoinHeld>();
        h->conn = connection();
        std::vector<reasoner::JoinGoal> goals;
        std::vector<term_t> vars;  // the distinct unbound variables, by id
        int gi = 0;
        for_each_element(a0, [&](term_t goal) {
          atom_t name = 0;
          size_t arity = 0;
          if (!PL_get_name_arity(goal, &name, &arity)) throw_type_error("callable", goal);
          reasoner::JoinGoal g;
          g.kind = join_kind(name, arity, g.op);
          for (size_t i = 0; i < arity; ++i) {
            term_t arg = PL_new_term_ref();
            _PL_get_arg(i + 1, goal, arg);
            reasoner::JoinTerm t;
            if (PL_is_variable(arg)) {
              size_t id = 0;
              while (id < vars.size() && PL_compare(vars[id], arg) != 0) ++id;
              if (id == vars.size()) {
                vars.push_back(arg);
                h->var_pos.emplace_back(gi, static_cast<int>(i));
              }
              t.var = static_cast<int>(id);
            } else {
              switch (join_arg_kind(g.kind, arity, i)) {
                case ArgKind::Name:
                  t.text = get_name(arg);
                  break;
                case ArgKind::Type:
                  t.type = get_class(h->conn->store, arg);
                  break;
                case ArgKind::Time:
                  t.number = get_time(arg);
                  break;
                case ArgKind::Number:
                  t.number = get_number(arg);
                  break;
              }
            }
            g.args.push_back(std::move(t));
          }
          goals.push_back(std::move(g));
          ++gi;
        });
        h->cursor.emplace(h->conn->session, goals);
        return h;
      },
      [&](JoinHeld& h) {
        // The variables' term references, found again from their first positions.
        term_t list = PL_copy_term_ref(a0);
        term_t head = PL_new_term_ref();
        std::vector<term_t> goal_refs;
        while (PL_get_list(list, head, list)) goal_refs.push_back(PL_copy_term_ref(head));
        term_t arg = PL_new_term_ref();
        for (const auto& o : h.cursor->outputs()) {
          const auto& [g, i] = h.var_pos[static_cast<size_t>(o.var)];
          _PL_get_arg(static_cast<size_t>(i) + 1, goal_refs[static_cast<size_t>(g)], arg);
          bool ok = o.kind == reasoner::JoinCursor::Out::Text
                        ? (o.column == 0 ? h.cache.unify(arg, h.cursor->text(o.column))
                                         : unify_atom(arg, h.cursor->text(o.column)))
                        : unify_opt_float(arg, h.cursor->real(o.column));
          if (!ok) return false;
        }
        return true;
      });
}

// '$placekb_ontologies'(-Names): the file names of the stored ontologies, in ingest order.
foreign_t pl_ontologies(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    term_t list = PL_copy_term_ref(a0);
    term_t head = PL_new_term_ref();
    for (const auto& o : db::list_ontologies(current_store())) {
      if (!check(PL_unify_list(list, head, list)) || !unify_atom(head, o.name)) return false;
    }
    return check(PL_unify_nil(list));
  });
}

// Resolves (Episode, Actor) for actor_pose/actor_traj, with ISO existence errors.
int64_t actor_pk(Connection& c, term_t ep, term_t actor) {
  std::string e = get_name(ep);
  std::string a = get_name(actor);
  auto l = c.poses.lookup(e, a);
  if (!l.episode_found) throw_existence_error("episode", ep);
  if (!l.pk) throw_existence_error("actor", actor);
  return *l.pk;
}

bool unify_pose(term_t t, const db::PoseSample& s) {
  const double v[7] = {s.x, s.y, s.z, s.qx, s.qy, s.qz, s.qw};
  return unify_float_list(t, v);
}

// actor_pose(+Episode, +Actor, +Time, -[X,Y,Z,QX,QY,QZ,QW])
foreign_t pl_actor_pose(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    const auto& conn = connection();
    double t = get_time(a0 + 2);
    int64_t pk = actor_pk(*conn, a0, a0 + 1);
    auto s = conn->poses.at(pk, t);
    return s && unify_pose(a0 + 3, *s);
  });
}

// actor_traj(+Episode, +Actor, +Start, +End, +DT, -[pose(T, [X,...,QW]), ...])
foreign_t pl_actor_traj(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    const auto& conn = connection();
    double start = get_time(a0 + 2);
    double end = get_time(a0 + 3);
    double dt = get_number(a0 + 4);
    if (!(dt > 0)) throw_domain_error("positive_number", a0 + 4);
    int64_t pk = actor_pk(*conn, a0, a0 + 1);
    auto samples = conn->poses.trajectory(pk, start, end, dt);
    term_t list = PL_copy_term_ref(a0 + 5);
    term_t head = PL_new_term_ref();
    term_t pose = PL_new_term_ref();
    static const functor_t f_pose = functor("pose", 2);
    for (const auto& s : samples) {
      PL_put_variable(pose);
      if (!check(PL_unify_list(list, head, list)) || !unify_pose(pose, s) ||
          !check(PL_unify_term(head, PL_FUNCTOR, f_pose, PL_FLOAT, s.t, PL_TERM, pose))) {
        return false;
      }
    }
    return check(PL_unify_nil(list));
  });
}

// placement(?Episode, ?Object, ?Type, -storage(S,X,Y,Yaw), -destination(S,X,Y,Yaw), ?Arm)
struct PlacementCursor : RowCursor<db::Placement> {
  std::array<bool, 6> bound{};
};

// t = F(Surface, X, Y, Yaw), F storage/4 or destination/4.
bool unify_location(term_t t, functor_t f, const std::optional<std::string>& surface,
                    const std::optional<Pose2D>& pose) {
  term_t args = PL_new_term_refs(4);
  if (!unify_opt_atom(args, surface)) return false;
  if (!unify_opt_float(args + 1, pose ? std::optional(pose->x) : std::nullopt) ||
      !unify_opt_float(args + 2, pose ? std::optional(pose->y) : std::nullopt) ||
      !unify_opt_float(args + 3, pose ? std::optional(pose->yaw) : std::nullopt)) {
    return false;
  }
  term_t c = PL_new_term_ref();
  check(PL_cons_functor_v(c, f, args));
  return check(PL_unify(t, c));
}

foreign_t pl_placement(term_t a0, int arity, control_t ctx) {
  return nondet<PlacementCursor>(
      ctx,
      [&] {
        db::PlacementFilter f;
        f.episode = get_opt_text(a0);
        auto object = get_opt_text(a0 + 1);
        f.type = get_opt_type(a0 + 2);
        auto arm = get_opt_text(a0 + 5);
        const auto& conn = connection();
        auto c = std::make_unique<PlacementCursor>();
        for (auto& p : db::list_placements(conn->store, f)) {
          if (object && p.object != *object) continue;
          if (arm && p.arm != *arm) continue;
          c->rows.push_back(std::move(p));
        }
        for (int i = 0; i < arity; ++i) c->bound[i] = bound(a0 + i);
        return c;
      },
      [&](PlacementCursor& c) {
        static const functor_t f_storage = functor("storage", 4),
                               f_destination = functor("destination", 4);
        const auto& p = c.row();
        auto nil_if_empty = [](const std::string& s) {
          return s.empty() ? std::optional<std::string>() : std::optional<std::string>(s);
        };
        return (c.bound[0] || unify_opt_atom(a0, nil_if_empty(p.episode))) &&
               (c.bound[1] || unify_opt_atom(a0 + 1, nil_if_empty(p.object))) &&
               (c.bound[2] || unify_atom(a0 + 2, p.type)) &&
               unify_location(a0 + 3, f_storage, p.from_location, p.from) &&
               unify_location(a0 + 4, f_destination, p.to_location, p.to) &&
               (c.bound[5] || unify_opt_atom(a0 + 5, nil_if_empty(p.arm)));
      });
}

}  // namespace

void install_knowrob() {
  using R = reasoner::Role;
  register_predicates({
      {"ep_inst", 1, pl_ep_inst, kNondet},
      {"ep_start_end_time", 3, pl_ep_start_end_time, kNondet},
      {"u_occurs", 4, pl_u_occurs, kNondet},
      {"u_occurs", 5, pl_u_occurs, kNondet},
      {"event_type", 2, pl_event_type, kNondet},
      {"obj_type", 2, pl_obj_type, kNondet},
      {"acted_on", 2, pl_participant<R::ObjectActedOn, true>, kNondet},
      {"object_acted_on", 2, pl_participant<R::ObjectActedOn, false>, kNondet},
      {"performed_by", 2, pl_participant<R::PerformedBy, false>, kNondet},
      {"in_contact", 3, pl_in_contact, kNondet},
      {"objects_in_contact", 3, pl_objects_in_contact, kNondet},
      {"ep_tag", 2, pl_ep_tag, kNondet},
      {"u_task_context", 2, pl_u_task_context, kNondet},
      {"u_acted_on", 2, pl_participant<R::ObjectActedOn, false>, kNondet},
      {"owl_subclass_of", 2, pl_owl_subclass_of, kNondet},
      {"$placekb_triple", 4, pl_triple, kNondet},
      {"$placekb_ontologies", 1, pl_ontologies, kDet},
      {"$placekb_join", 1, pl_join, kNondet},
      {"supported_by", 4, pl_supported_by, kNondet},
      {"actor_pose", 4, pl_actor_pose, kDet},
      {"actor_traj", 6, pl_actor_traj, kDet},
      {"placement", 6, pl_placement, kNondet},
  });
}

}  // namespace placekb::pl
