// What the pose streams say, from Prolog (SPEC §6): actor_pose/4 and actor_traj/6 through
// the connection's db::PoseReader, and placement/6 over the placements extracted from them
// (db/placements.h).
//
// placement/6 lives with the KnowRob queries rather than with the learned knowledge
// (learn4pl.cpp): it reads the placements extracted from the episode logs (what the
// thesis's KnowRob CSV queries returned, SPEC §3), not anything learned, and it follows
// their conventions: bound arguments are matched in the query and not unified again,
// missing values are 'NIL'.
#include <array>
#include <memory>
#include <optional>
#include <string>

#include "db/placements.h"
#include "db/poses.h"
#include "prolog/knowrob4pl.h"
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"

namespace placekb::pl {

namespace {

using namespace knowrob;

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

void install_knowrob_poses() {
  register_predicates({
      {"actor_pose", 4, pl_actor_pose, kDet},
      {"actor_traj", 6, pl_actor_traj, kDet},
      {"placement", 6, pl_placement, kNondet},
  });
}

}  // namespace placekb::pl
