#include "reasoner/placements.h"

#include <fmt/format.h>

#include <algorithm>
#include <tuple>

#include "base/geometry.h"
#include "db/poses.h"

namespace placekb::reasoner {

namespace {

struct EpisodeInfo {
  std::string name, kitchen, human, context, table;
};

struct Candidate {
  bool supported;  // SupportedBySituation (else TouchingSituation)
  bool surface;    // partner kind is 'surface'
  double start;
  std::string name;  // partner entity name
  int64_t pk;
  std::string cls;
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
      : episode_id_(episode_id), kitchen_(std::move(kitchen)), poses_(store) {
    // Contacts of one entity whose closed interval meets [lo, hi]. A NULL end is
    // open-ended; a contact without a start time cannot be placed in time and is ignored.
    contacts_ = store.prepare(R"sql(
      SELECT ev.type = 'SupportedBySituation', ev.start_time, s.pk, s.name, s.kind, s.class,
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
    surface_row_ =
        store.prepare("SELECT x, y, qx, qy, qz, qw FROM surfaces WHERE kitchen = ?1 AND name = ?2");
  }

  std::optional<Candidate> best_partner(int64_t object_pk, double lo, double hi) {
    contacts_.reset();
    contacts_.bind_all(object_pk, episode_id_, lo, hi);
    std::optional<Candidate> best;
    while (contacts_.step()) {
      Candidate c{contacts_.int64(0) != 0,
                  contacts_.text_view(4) == "surface",
                  contacts_.real(1),
                  contacts_.text(3),
                  contacts_.int64(2),
                  contacts_.text(5),
                  std::nullopt};
      bool has_pose = true;
      for (int col = 6; col <= 11; ++col) has_pose = has_pose && !contacts_.is_null(col);
      if (has_pose) {
        c.pose = Pose2D{contacts_.real(6), contacts_.real(7),
                        yaw_from_quaternion(contacts_.real(8), contacts_.real(9),
                                            contacts_.real(10), contacts_.real(11))};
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

  // The surface's planar pose: its entity's pose, else the kitchen's surfaces row by
  // entity name, else by class.
  std::optional<Pose2D> surface_pose(const Candidate& c) {
    if (c.pose) return c.pose;
    for (const auto& key : {c.name, c.cls}) {
      surface_row_.reset();
      surface_row_.bind_all(kitchen_, key);
      if (surface_row_.step()) {
        return Pose2D{surface_row_.real(0), surface_row_.real(1),
                      yaw_from_quaternion(surface_row_.real(2), surface_row_.real(3),
                                          surface_row_.real(4), surface_row_.real(5))};
      }
    }
    return std::nullopt;
  }

  std::optional<Pose2D> object_pose(int64_t object_pk, double t) {
    auto s = poses_.at(object_pk, t);
    if (!s) return std::nullopt;
    return Pose2D{s->x, s->y, yaw_from_quaternion(s->qx, s->qy, s->qz, s->qw)};
  }

 private:
  int64_t episode_id_;
  std::string kitchen_;
  db::PoseReader poses_;
  db::Statement contacts_, placing_, surface_row_;
};

void bind_pose(db::Statement& st, int first, const std::optional<Pose2D>& p) {
  if (p) {
    st.bind(first, p->x).bind(first + 1, p->y).bind(first + 2, p->yaw);
  } else {
    st.bind(first, nullptr).bind(first + 1, nullptr).bind(first + 2, nullptr);
  }
}

std::optional<Pose2D> read_pose(const db::Statement& st, int first) {
  if (st.is_null(first) || st.is_null(first + 1) || st.is_null(first + 2)) return std::nullopt;
  return Pose2D{st.real(first), st.real(first + 1), st.real(first + 2)};
}

}  // namespace

size_t extract_placements(const db::Store& store, int64_t episode_id) {
  EpisodeInfo ep;
  {
    auto q = store.prepare(
        "SELECT name, kitchen, human, context, table_name FROM episodes WHERE id = ?1");
    q.bind(1, episode_id);
    if (!q.step())
      throw Error(Error::Kind::NotFound, fmt::format("no episode with id {}", episode_id));
    ep = {q.text(0), q.text(1), q.text(2), q.text(3), q.text(4)};
  }

  db::Transaction scope(store);
  auto del = store.prepare("DELETE FROM placements WHERE episode_id = ?1");
  del.bind(1, episode_id).run();

  size_t n = 0;
  {  // the extractor's pose reader (its blob handle) ends before the commit
    Extractor ex(store, episode_id, ep.kitchen);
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

    auto ins = store.prepare(R"sql(
    INSERT INTO placements(episode_id, source, source_row, kitchen, human, context, table_name,
      object, type, grasp_event, arm,
      from_location, from_x, from_y, from_yaw, from_time,
      to_location, to_x, to_y, to_yaw, to_time,
      from_sx, from_sy, from_syaw, to_sx, to_sy, to_syaw, complete)
    VALUES (?1, 'episode', NULL, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9,
      ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19,
      ?20, ?21, ?22, ?23, ?24, ?25, ?26))sql");

    while (grasps.step()) {
      double g_start = grasps.real(1), g_end = grasps.real(2);
      int64_t obj = grasps.int64(3);
      std::string arm = arm_of(grasps.text_view(7), grasps.text_view(6));

      double rest = ex.rest_time(obj, g_start, g_end);
      auto from_c = ex.best_partner(obj, g_start, g_start);
      auto to_c = ex.best_partner(obj, rest, rest + kRestSlack);
      auto from = ex.object_pose(obj, g_start);
      auto to = ex.object_pose(obj, rest);

      std::optional<Pose2D> from_s, to_s;
      if (from && from_c)
        if (auto sp = ex.surface_pose(*from_c)) from_s = to_surface_frame(*from, *sp);
      if (to && to_c)
        if (auto sp = ex.surface_pose(*to_c)) to_s = to_surface_frame(*to, *sp);

      bool complete = from_c && to_c && from && to;
      auto loc = [](const std::optional<Candidate>& c) {
        return c ? std::optional<std::string>(c->name) : std::nullopt;
      };

      ins.reset();
      ins.bind_all(episode_id, ep.kitchen, ep.human, ep.context, ep.table, grasps.text(4),
                   grasps.text(5), grasps.text(0));
      ins.bind(9, arm.empty() ? std::optional<std::string>() : std::optional<std::string>(arm));
      ins.bind(10, loc(from_c));
      bind_pose(ins, 11, from);
      ins.bind(14, g_start);
      ins.bind(15, loc(to_c));
      bind_pose(ins, 16, to);
      ins.bind(19, rest);
      bind_pose(ins, 20, from_s);
      bind_pose(ins, 23, to_s);
      ins.bind(26, complete ? 1 : 0);
      ins.run();
      ++n;
    }
  }
  scope.commit();
  return n;
}

size_t refresh_placements(const db::Store& store) {
  std::vector<int64_t> ids;
  auto q = store.prepare(
      "SELECT id FROM episodes e WHERE NOT EXISTS "
      "(SELECT 1 FROM placements p WHERE p.episode_id = e.id) ORDER BY id");
  while (q.step()) ids.push_back(q.int64(0));
  q = db::Statement();  // finish the read before writing
  for (int64_t id : ids) extract_placements(store, id);
  return ids.size();
}

std::optional<db::Statement> detail::query_placements(const db::Store& store,
                                                      const PlacementFilter& f,
                                                      std::string_view select) {
  std::string sql = fmt::format(R"sql(
    SELECT {}
    FROM placements p LEFT JOIN episodes ep ON ep.id = p.episode_id
    WHERE (?1 IS NULL OR ep.name = ?1) AND (?2 IS NULL OR p.kitchen = ?2)
      AND (?3 IS NULL OR p.human = ?3) AND (?4 IS NULL OR p.context = ?4)
      AND (?5 IS NULL OR p.table_name = ?5) AND (?6 = 0 OR p.complete = 1))sql",
                                select);
  std::vector<std::string> types;
  if (f.type) {
    types = resolve_type(store, *f.type);
    if (types.empty()) return std::nullopt;
    sql += " AND p.type IN (";
    for (size_t i = 0; i < types.size(); ++i) sql += i ? ",?" : "?";
    sql += ")";
  }
  sql += " ORDER BY p.episode_id IS NOT NULL, p.source, p.source_row, ep.name, p.from_time, p.pk";

  auto q = store.prepare(sql);
  q.bind_all(f.episode, f.kitchen, f.human, f.context, f.table, f.complete_only ? 1 : 0);
  for (size_t i = 0; i < types.size(); ++i) q.bind(static_cast<int>(7 + i), types[i]);
  return q;
}

std::vector<Placement> list_placements(const db::Store& store, const PlacementFilter& f) {
  auto stmt = detail::query_placements(store, f, R"sql(
           p.pk, p.episode_id, coalesce(ep.name, ''), p.source, p.source_row,
           p.kitchen, p.human, p.context, p.table_name,
           coalesce(p.object, ''), p.type, coalesce(p.grasp_event, ''), coalesce(p.arm, ''),
           p.from_location, p.to_location,
           p.from_x, p.from_y, p.from_yaw, p.to_x, p.to_y, p.to_yaw,
           p.from_sx, p.from_sy, p.from_syaw, p.to_sx, p.to_sy, p.to_syaw,
           p.from_time, p.to_time, p.complete)sql");
  if (!stmt) return {};
  auto& q = *stmt;
  std::vector<Placement> out;
  while (q.step()) {
    Placement p;
    p.pk = q.int64(0);
    if (!q.is_null(1)) p.episode_id = q.int64(1);
    p.episode = q.text(2);
    p.source = q.text(3);
    if (!q.is_null(4)) p.source_row = q.int64(4);
    p.kitchen = q.text(5);
    p.human = q.text(6);
    p.context = q.text(7);
    p.table = q.text(8);
    p.object = q.text(9);
    p.type = q.text(10);
    p.grasp_event = q.text(11);
    p.arm = q.text(12);
    p.from_location = q.opt_text(13);
    p.to_location = q.opt_text(14);
    p.from = read_pose(q, 15);
    p.to = read_pose(q, 18);
    p.from_surface = read_pose(q, 21);
    p.to_surface = read_pose(q, 24);
    p.from_time = q.opt_real(27);
    p.to_time = q.opt_real(28);
    p.complete = q.int64(29) != 0;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace placekb::reasoner
