#include "reasoner/placements.h"

#include <fmt/format.h>

#include <algorithm>
#include <tuple>

#include "base/geometry.h"
#include "db/poses.h"
#include "db/surfaces.h"

namespace placekb::reasoner {

namespace {

struct Candidate {
  bool supported;  // SupportedBySituation (else TouchingSituation)
  bool surface;    // partner kind is 'surface'
  double start;
  std::string name;            // partner entity name
  std::string cls;             // partner entity class
  std::optional<Pose2D> pose;  // the partner entity's own pose, if stored
};

// True when a ranks before b (see the header: supported, surface, latest start, name).
bool better(const Candidate& a, const Candidate& b) {
  return std::tuple(!a.supported, !a.surface, -a.start, a.name) <
         std::tuple(!b.supported, !b.surface, -b.start, b.name);
}

std::string arm_of(std::string_view hand_class, std::string_view hand_name) {
  for (auto s : {hand_class, hand_name}) {
    if (s.starts_with("LeftHand")) return "LEFT";
    if (s.starts_with("RightHand")) return "RIGHT";
  }
  return "";
}

class Extractor {
 public:
  Extractor(const db::Store& store, int64_t episode_id, std::string kitchen)
      : store_(store), episode_id_(episode_id), kitchen_(std::move(kitchen)), poses_(store) {
    // Contacts of one entity whose closed interval meets [lo, hi]. A NULL end is
    // open-ended; a contact without a start time cannot be placed in time and is ignored.
    contacts_ = store.prepare(R"sql(
      SELECT ev.type = 'SupportedBySituation', ev.start_time, s.name, s.kind, s.class,
             s.x, s.y, s.qx, s.qy, s.qz, s.qw
      FROM event_participants po
      JOIN events ev ON ev.pk = po.event_pk
      JOIN event_participants ps ON ps.event_pk = ev.pk
      JOIN entities s ON s.pk = ps.entity_pk
      WHERE po.entity_pk = ?1 AND ev.episode_id = ?2
        AND ev.start_time IS NOT NULL AND ev.start_time <= ?4
        AND (ev.end_time IS NULL OR ev.end_time >= ?3)
        AND s.pk <> po.entity_pk AND s.kind NOT IN ('hand', 'camera')
        AND ((ev.type = 'SupportedBySituation' AND po.role = 'isSupported'
                AND ps.role = 'isSupporting')
          OR (ev.type = 'TouchingSituation' AND po.role = 'inContact'
                AND ps.role = 'inContact')))sql");
    placing_ = store.prepare(R"sql(
      SELECT p.start_time, p.end_time, p.name
      FROM event_participants pp JOIN events p ON p.pk = pp.event_pk
      WHERE pp.entity_pk = ?1 AND pp.role = 'objectActedOn' AND p.episode_id = ?2
        AND p.type = 'PlacingSomething' AND p.end_time BETWEEN ?3 AND ?4)sql");
  }

  std::optional<Candidate> best_partner(int64_t object_pk, double lo, double hi) {
    contacts_.reset();
    contacts_.bind_all(object_pk, episode_id_, lo, hi);
    std::optional<Candidate> best;
    while (contacts_.step()) {
      Candidate c{.supported = contacts_.int64(0) != 0,
                  .surface = contacts_.text_view(3) == "surface",
                  .start = contacts_.real(1),
                  .name = contacts_.text(2),
                  .cls = contacts_.text(4),
                  .pose = std::nullopt};
      bool has_pose = true;
      for (int col = 5; col <= 10; ++col) has_pose = has_pose && !contacts_.is_null(col);
      if (has_pose) {
        c.pose = Pose2D{contacts_.real(5), contacts_.real(6),
                        yaw_from_quaternion(contacts_.real(7), contacts_.real(8), contacts_.real(9),
                                            contacts_.real(10))};
      }
      if (!best || better(c, *best)) best = std::move(c);
    }
    return best;
  }

  // The rest time: see "matching PlacingSomething" in the header.
  double rest_time(int64_t object_pk, double g_start, double g_end) {
    placing_.reset();
    placing_.bind_all(object_pk, episode_id_, g_start, g_end + kPlacingSlack);
    std::optional<std::tuple<double, double, std::string>> best;  // (|end-G.end|, start, name)
    double rest = g_end;
    while (placing_.step()) {
      double start = placing_.is_null(0) ? placing_.real(1) : placing_.real(0);
      double end = placing_.real(1);
      std::tuple key(std::abs(end - g_end), start, placing_.text(2));
      if (!best || key < *best) {
        best = key;
        rest = end;
      }
    }
    return rest;
  }

  // The surface's planar pose: its entity's pose, else its `surfaces` row (found by the
  // entity's name or class, see db/surfaces.h).
  std::optional<Pose2D> surface_pose(const Candidate& c) {
    if (c.pose) return c.pose;
    return db::surface_pose(store_, kitchen_, c.name, c.cls);
  }

  std::optional<Pose2D> object_pose(int64_t object_pk, double t) {
    auto s = poses_.at(object_pk, t);
    if (!s) return std::nullopt;
    return Pose2D{s->x, s->y, yaw_from_quaternion(s->qx, s->qy, s->qz, s->qw)};
  }

  // One end of the placement: the location that holds the object during [lo, hi] (see
  // best_partner), its pose at t, and that pose in the location's frame. True when both
  // the location and the pose are known.
  bool fill(db::PlacementRow::End& end, int64_t object_pk, double lo, double hi, double t) {
    const auto partner = best_partner(object_pk, lo, hi);
    const auto pose = object_pose(object_pk, t);
    std::optional<Pose2D> rel;
    if (pose && partner)
      if (auto sp = surface_pose(*partner)) rel = to_surface_frame(*pose, *sp);
    end = {};
    if (partner) end.location = partner->name;
    if (pose) {
      end.x = pose->x;
      end.y = pose->y;
      end.yaw = pose->yaw;
    }
    if (rel) {
      end.sx = rel->x;
      end.sy = rel->y;
      end.syaw = rel->yaw;
    }
    end.time = t;
    return partner && pose;
  }

 private:
  const db::Store& store_;
  int64_t episode_id_;
  std::string kitchen_;
  db::PoseReader poses_;
  db::Statement contacts_, placing_;
};

}  // namespace

size_t extract_placements(const db::Store& store, int64_t episode_id) {
  db::PlacementRow row;
  {
    auto q =
        store.prepare("SELECT kitchen, human, context, table_name FROM episodes WHERE id = ?1");
    q.bind(1, episode_id);
    if (!q.step())
      throw Error(Error::Kind::NotFound, fmt::format("no episode with id {}", episode_id));
    row.episode_id = episode_id;
    row.source = "episode";
    row.kitchen = q.text(0);
    row.human = q.text(1);
    row.context = q.text(2);
    row.table = q.text(3);
  }

  db::Transaction scope(store);
  db::delete_episode_placements(store, episode_id);
  size_t n = 0;
  {  // the extractor's pose reader (its blob handle) ends before the commit
    Extractor ex(store, episode_id, row.kitchen);
    auto grasps = store.prepare(R"sql(
      SELECT g.name, g.start_time, coalesce(g.end_time, g.start_time), o.pk, o.name, o.class,
             h.name, h.class
      FROM events g
      JOIN entities o ON o.pk = (SELECT entity_pk FROM event_participants
                                 WHERE event_pk = g.pk AND role = 'objectActedOn'
                                 ORDER BY ord LIMIT 1)
      LEFT JOIN entities h ON h.pk = (SELECT entity_pk FROM event_participants
                                      WHERE event_pk = g.pk AND role = 'performedBy'
                                      ORDER BY ord LIMIT 1)
      WHERE g.episode_id = ?1 AND g.type = 'GraspingSomething' AND g.start_time IS NOT NULL
      ORDER BY g.start_time, g.name)sql");
    grasps.bind(1, episode_id);
    while (grasps.step()) {
      const double g_start = grasps.real(1), g_end = grasps.real(2);
      const int64_t obj = grasps.int64(3);
      const std::string arm = arm_of(grasps.text_view(7), grasps.text_view(6));
      const double rest = ex.rest_time(obj, g_start, g_end);
      row.object = grasps.text(4);
      row.type = grasps.text(5);
      row.grasp_event = grasps.text(0);
      row.arm = arm.empty() ? std::nullopt : std::optional<std::string>(arm);
      const bool from_ok = ex.fill(row.from, obj, g_start, g_start, g_start);
      const bool to_ok = ex.fill(row.to, obj, rest, rest + kRestSlack, rest);
      row.complete = from_ok && to_ok;
      db::insert_placement(store, row);
      ++n;
    }
  }
  scope.commit();
  return n;
}

size_t refresh_placements(const db::Store& store) {
  // A read-only store is read as it is (SPEC section 11); an episode without placements
  // may hold none (no placing in it), so this is not worth an error.
  if (store.read_only()) return 0;
  const std::vector<int64_t> ids = db::episodes_without_placements(store);
  for (int64_t id : ids) extract_placements(store, id);
  return ids.size();
}

}  // namespace placekb::reasoner
