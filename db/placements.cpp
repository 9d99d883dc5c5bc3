#include "db/placements.h"

#include <fmt/format.h>

#include "db/aliases.h"

namespace placekb::db {

namespace {

// The columns of PlacementRow, in the order read_row reads them.
constexpr std::string_view kRowColumns = R"sql(
    p.pk, coalesce(ep.name, ''), p.episode_id, p.source, p.source_row,
    p.kitchen, p.human, p.context, p.table_name, p.type, p.object, p.grasp_event, p.arm,
    p.from_location, p.from_x, p.from_y, p.from_yaw, p.from_sx, p.from_sy, p.from_syaw, p.from_time,
    p.to_location, p.to_x, p.to_y, p.to_yaw, p.to_sx, p.to_sy, p.to_syaw, p.to_time,
    p.complete)sql";

std::optional<int64_t> opt_int(const Statement& q, int col) {
  return q.is_null(col) ? std::nullopt : std::optional<int64_t>(q.int64(col));
}

PlacementRow::End read_end(const Statement& q, int first) {
  return {q.opt_text(first),     q.opt_real(first + 1), q.opt_real(first + 2),
          q.opt_real(first + 3), q.opt_real(first + 4), q.opt_real(first + 5),
          q.opt_real(first + 6), q.opt_real(first + 7)};
}

PlacementRow read_row(const Statement& q) {
  PlacementRow r;
  r.pk = q.int64(0);
  r.episode = q.text(1);
  r.episode_id = opt_int(q, 2);
  r.source = q.text(3);
  r.source_row = opt_int(q, 4);
  r.kitchen = q.text(5);
  r.human = q.text(6);
  r.context = q.text(7);
  r.table = q.text(8);
  r.type = q.text(9);
  r.object = q.opt_text(10);
  r.grasp_event = q.opt_text(11);
  r.arm = q.opt_text(12);
  r.from = read_end(q, 13);
  r.to = read_end(q, 21);
  r.complete = q.int64(29) != 0;
  return r;
}

std::optional<Pose2D> pose(const std::optional<double>& x, const std::optional<double>& y,
                           const std::optional<double>& yaw) {
  if (!x || !y || !yaw) return std::nullopt;
  return Pose2D{*x, *y, *yaw};
}

std::optional<Pose2D> read_pose(const Statement& q, int first) {
  if (q.is_null(first) || q.is_null(first + 1) || q.is_null(first + 2)) return std::nullopt;
  return Pose2D{q.real(first), q.real(first + 1), q.real(first + 2)};
}

std::optional<std::string_view> opt_view(const Statement& q, int col) {
  return q.is_null(col) ? std::nullopt : std::optional<std::string_view>(q.text_view(col));
}

}  // namespace

void for_each_placement(const Store& store, const PlacementFilter& f,
                        const std::function<void(const PlacementRow&)>& fn) {
  std::string sql = fmt::format(R"sql(
    SELECT {}
    FROM placements p LEFT JOIN episodes ep ON ep.id = p.episode_id
    WHERE (?1 IS NULL OR ep.name = ?1) AND (?2 IS NULL OR p.kitchen = ?2)
      AND (?3 IS NULL OR p.human = ?3) AND (?4 IS NULL OR p.context = ?4)
      AND (?5 IS NULL OR p.table_name = ?5) AND (?6 = 0 OR p.complete = 1))sql",
                                kRowColumns);
  std::vector<std::string> types;
  if (f.type) {
    types = resolve_type(store, *f.type);
    if (types.empty()) return;
    sql += " AND p.type IN (";
    for (size_t i = 0; i < types.size(); ++i) sql += i ? ",?" : "?";
    sql += ")";
  }
  sql += " ORDER BY p.episode_id IS NOT NULL, p.source, p.source_row, ep.name, p.from_time, p.pk";

  auto q = store.prepare(sql);
  q.bind_all(f.episode, f.kitchen, f.human, f.context, f.table, f.complete_only ? 1 : 0);
  for (size_t i = 0; i < types.size(); ++i) q.bind(static_cast<int>(7 + i), types[i]);
  while (q.step()) fn(read_row(q));
}

std::vector<Placement> list_placements(const Store& store, const PlacementFilter& f) {
  std::vector<Placement> out;
  for_each_placement(store, f, [&](const PlacementRow& r) {
    Placement p;
    p.pk = r.pk;
    p.episode_id = r.episode_id;
    p.episode = r.episode;
    p.source = r.source;
    p.source_row = r.source_row;
    p.kitchen = r.kitchen;
    p.human = r.human;
    p.context = r.context;
    p.table = r.table;
    p.object = r.object.value_or("");
    p.type = r.type;
    p.grasp_event = r.grasp_event.value_or("");
    p.arm = r.arm.value_or("");
    p.from_location = r.from.location;
    p.to_location = r.to.location;
    p.from = pose(r.from.x, r.from.y, r.from.yaw);
    p.to = pose(r.to.x, r.to.y, r.to.yaw);
    p.from_surface = pose(r.from.sx, r.from.sy, r.from.syaw);
    p.to_surface = pose(r.to.sx, r.to.sy, r.to.syaw);
    p.from_time = r.from.time;
    p.to_time = r.to.time;
    p.complete = r.complete;
    out.push_back(std::move(p));
  });
  return out;
}

void for_each_complete_placement(const Store& store,
                                 const std::function<void(const CompletePlacement&)>& f) {
  auto q = store.prepare(
      "SELECT kitchen, human, context, table_name, type, from_location, to_location, "
      "from_x, from_y, from_yaw, to_x, to_y, to_yaw, from_sx, from_sy, from_syaw, "
      "to_sx, to_sy, to_syaw, pk FROM placements WHERE complete = 1 "
      "ORDER BY kitchen, human, context, table_name, type");
  while (q.step()) {
    f({q.int64(19), q.text_view(0), q.text_view(1), q.text_view(2), q.text_view(3), q.text_view(4),
       opt_view(q, 5), opt_view(q, 6), read_pose(q, 7), read_pose(q, 10), read_pose(q, 13),
       read_pose(q, 16)});
  }
}

void insert_placement(const Store& store, const PlacementRow& r) {
  auto ins = store.cached(R"sql(
    INSERT INTO placements(episode_id, source, source_row, kitchen, human, context, table_name,
      type, object, grasp_event, arm,
      from_location, from_x, from_y, from_yaw, from_sx, from_sy, from_syaw, from_time,
      to_location, to_x, to_y, to_yaw, to_sx, to_sy, to_syaw, to_time, complete)
    VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?))sql");
  ins->bind_all(r.episode_id, r.source, r.source_row, r.kitchen, r.human, r.context, r.table,
                r.type, r.object, r.grasp_event, r.arm);
  int i = 12;
  for (const PlacementRow::End* e : {&r.from, &r.to}) {
    ins->bind(i++, e->location);
    for (const auto* v : {&e->x, &e->y, &e->yaw, &e->sx, &e->sy, &e->syaw, &e->time})
      ins->bind(i++, *v);
  }
  ins->bind(i, r.complete ? 1 : 0);
  ins->run();
}

int64_t delete_episode_placements(const Store& store, int64_t episode_id) {
  auto del = store.cached("DELETE FROM placements WHERE episode_id = ?1");
  del->bind(1, episode_id);
  del->run();
  return store.changes();
}

int64_t delete_imported_placements(const Store& store, std::string_view source) {
  auto del = store.cached("DELETE FROM placements WHERE episode_id IS NULL AND source = ?1");
  del->bind(1, source);
  del->run();
  return store.changes();
}

std::vector<ImportSummary> list_imports(const Store& store) {
  auto q = store.prepare(
      "SELECT source, count(*) FROM placements WHERE episode_id IS NULL "
      "GROUP BY source ORDER BY source");
  std::vector<ImportSummary> out;
  while (q.step()) out.push_back({q.text(0), q.int64(1)});
  return out;
}

std::vector<PlacementRow> imported_rows(const Store& store, std::string_view name) {
  auto q = store.prepare(fmt::format(R"sql(
    SELECT {}
    FROM placements p LEFT JOIN episodes ep ON ep.id = p.episode_id
    WHERE p.episode_id IS NULL AND p.source = ?1 ORDER BY p.source_row, p.pk)sql",
                                     kRowColumns));
  q.bind(1, name);
  std::vector<PlacementRow> out;
  while (q.step()) out.push_back(read_row(q));
  return out;
}

PlacementCounts count_placements(const Store& store) {
  auto q = store.prepare(R"sql(
    SELECT count(*), coalesce(sum(complete), 0),
      coalesce(sum(complete = 0 AND (from_location IS NULL OR to_location IS NULL)), 0),
      coalesce(sum(complete = 0 AND (from_x IS NULL OR from_y IS NULL OR from_yaw IS NULL OR
                                     to_x IS NULL OR to_y IS NULL OR to_yaw IS NULL)), 0)
    FROM placements)sql");
  q.step();
  return {q.int64(0), q.int64(1), q.int64(2), q.int64(3)};
}

std::vector<int64_t> episodes_without_placements(const Store& store) {
  auto q = store.prepare(
      "SELECT id FROM episodes e WHERE NOT EXISTS "
      "(SELECT 1 FROM placements p WHERE p.episode_id = e.id) ORDER BY id");
  std::vector<int64_t> ids;
  while (q.step()) ids.push_back(q.int64(0));
  return ids;
}

int64_t count_imported_placements(const Store& store) {
  auto q = store.prepare("SELECT count(*) FROM placements WHERE episode_id IS NULL");
  q.step();
  return q.int64(0);
}

}  // namespace placekb::db
