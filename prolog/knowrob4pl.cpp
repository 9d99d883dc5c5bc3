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
#include <array>

#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"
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
  template <class F>
  Held(std::shared_ptr<Connection> c, const F& filter)
      : conn(std::move(c)), cursor(conn->session, filter) {}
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

// ---- KnowRob-style queries -----------------------------------------------------------

// ep_inst(?Episode)
foreign_t pl_ep_inst(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EpisodeCursor>;
  return nondet<H>(
      ctx, [&] { return hold<reasoner::EpisodeCursor>(get_opt_text(a0), a0, arity); },
      [&](H& h) { return out_atom(h.bound, a0, 0, h.cursor.name()); });
}

// ep_start_end_time(?Episode, ?Start, ?End)
foreign_t pl_ep_start_end_time(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EpisodeCursor>;
  return nondet<H>(
      ctx,
      [&] {
        get_opt_number(a0 + 1);  // type check
        get_opt_number(a0 + 2);
        return hold<reasoner::EpisodeCursor>(get_opt_text(a0), a0, arity);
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
        f.episode = get_opt_text(a0);
        f.event = get_opt_text(a0 + 1);
        if (ti >= 0) f.type = get_opt_type(a0 + ti);
        f.start = get_opt_number(a0 + si);
        f.end = get_opt_number(a0 + si + 1);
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

// event_type(?Event, ?Type)
foreign_t pl_event_type(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::TypeCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::TypeFilter f;
        f.instance = get_opt_text(a0);
        f.type = get_opt_type(a0 + 1);
        f.entities = false;
        return hold<reasoner::TypeCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.instance()) &&
               out_atom(h.bound, a0, 1, h.cursor.type(), h.cache[1]);
      });
}

// obj_type(?Instance, ?Type)
foreign_t pl_obj_type(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::TypeCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::TypeFilter f;
        f.instance = get_opt_text(a0);
        f.type = get_opt_type(a0 + 1);
        return hold<reasoner::TypeCursor>(f, a0, arity);
      },
      [&](H& h) {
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
        f.event = get_opt_text(a0);
        if (ByClass) {
          f.classes_only = true;
          f.entity_class = get_opt_type(a0 + 1);
        } else {
          f.entity = get_opt_text(a0 + 1);
        }
        return hold<reasoner::ParticipantCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.event()) &&
               (ByClass ? out_atom(h.bound, a0, 1, h.cursor.entity_class(), h.cache[1])
                        : out_atom(h.bound, a0, 1, h.cursor.entity()));
      });
}

// in_contact(?Event, ?A, ?B)
foreign_t pl_in_contact(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::ContactCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::ContactFilter f;
        f.event = get_opt_text(a0);
        f.a = get_opt_text(a0 + 1);
        f.b = get_opt_text(a0 + 2);
        return hold<reasoner::ContactCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.event()) &&
               out_atom(h.bound, a0, 1, h.cursor.a()) && out_atom(h.bound, a0, 2, h.cursor.b());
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

// Resolves (Episode, Actor) for actor_pose/actor_traj, with ISO existence errors.
int64_t actor_pk(Connection& c, term_t ep, term_t actor) {
  std::string e = get_text(ep);
  std::string a = get_text(actor);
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
    double t = get_number(a0 + 2);
    int64_t pk = actor_pk(*conn, a0, a0 + 1);
    auto s = conn->poses.at(pk, t);
    return s && unify_pose(a0 + 3, *s);
  });
}

// actor_traj(+Episode, +Actor, +Start, +End, +DT, -[pose(T, [X,...,QW]), ...])
foreign_t pl_actor_traj(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    const auto& conn = connection();
    double start = get_number(a0 + 2);
    double end = get_number(a0 + 3);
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
      {"supported_by", 4, pl_supported_by, kNondet},
      {"actor_pose", 4, pl_actor_pose, kDet},
      {"actor_traj", 6, pl_actor_traj, kDet},
      {"placement", 6, pl_placement, kNondet},
  });
}

}  // namespace placekb::pl
