// The KnowRob / knowrob_robcog queries of SPEC §6 over episodes, events and objects
// (ep_inst/1 ... supported_by/4), over the reasoner's cursors (reasoner/query.h), and the
// argument readers that every KnowRob foreign file shares (prolog/knowrob4pl.h). The other
// KnowRob families have their own files: knowrob_rdf4pl.cpp (ontologies and triples),
// knowrob_join4pl.cpp (conjunctions as one SQL join), knowrob_poses4pl.cpp (poses,
// trajectories and placement/6).
#include "prolog/knowrob4pl.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdlib>

#include "db/ontology.h"
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"
#include "reasoner/query.h"

namespace placekb::pl::knowrob {

namespace {

// The local part of an IRI ("...#X" or ".../X"); other text unchanged.
std::string strip_iri(std::string text) {
  if (text.find("://") == std::string::npos) return text;
  return std::string(db::iri_local_name(text));
}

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

}  // namespace

const functor_t& colon_functor() {
  static const functor_t f = functor(":", 2);
  return f;
}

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

std::string expand(const db::Store& store, const std::string& prefix, const std::string& local) {
  auto ns = db::namespace_of(store, prefix);
  return ns ? *ns + local : prefix + ":" + local;
}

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

}  // namespace placekb::pl::knowrob

namespace placekb::pl {

namespace {

using namespace knowrob;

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
      {"supported_by", 4, pl_supported_by, kNondet},
  });
}

}  // namespace placekb::pl
