// `placekb placements [--csv] [--json] [--episode E] [--type T] [--complete]`: the
// placements table (extracted and imported), as a readable table, the thesis CSV
// (SPEC §1.4) or JSON. Opening read-write first extracts episodes that have no
// placement rows yet, so a freshly ingested store shows its placements.
#include <fmt/format.h>

#include <iostream>
#include <optional>
#include <string>

#include "cli/command.h"
#include "cli/json.h"
#include "db/placements.h"
#include "db/store.h"
#include "reasoner/csv.h"
#include "reasoner/placements.h"

namespace {

using placekb::cli::json_number;
using placekb::cli::json_string;

using placekb::Pose2D;
using placekb::db::Placement;

std::string json_opt(const std::optional<std::string>& s) {
  return s ? json_string(*s) : "null";
}
std::string json_text(const std::string& s) {
  return s.empty() ? "null" : json_string(s);
}
std::string json_pose(const std::optional<Pose2D>& p) {
  return p ? fmt::format("{{\"x\":{},\"y\":{},\"yaw\":{}}}", p->x, p->y, p->yaw) : "null";
}

void print_json(const std::vector<Placement>& rows) {
  fmt::print("[");
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& p = rows[i];
    fmt::print(
        "{}\n{{\"pk\":{},\"episode\":{},\"source\":{},\"source_row\":{},\"kitchen\":{},"
        "\"human\":{},\"context\":{},\"table\":{},\"object\":{},\"type\":{},\"grasp_event\":{},"
        "\"arm\":{},\"from_location\":{},\"from\":{},\"from_surface\":{},\"from_time\":{},"
        "\"to_location\":{},\"to\":{},\"to_surface\":{},\"to_time\":{},\"complete\":{}}}",
        i ? "," : "", p.pk, json_text(p.episode), json_string(p.source),
        p.source_row ? std::to_string(*p.source_row) : "null", json_string(p.kitchen),
        json_string(p.human), json_string(p.context), json_string(p.table), json_text(p.object),
        json_string(p.type), json_text(p.grasp_event), json_text(p.arm), json_opt(p.from_location),
        json_pose(p.from), json_pose(p.from_surface), json_number(p.from_time),
        json_opt(p.to_location), json_pose(p.to), json_pose(p.to_surface), json_number(p.to_time),
        p.complete ? "true" : "false");
  }
  fmt::print("{}]\n", rows.empty() ? "" : "\n");
}

std::string cell_pose(const std::optional<Pose2D>& p) {
  return p ? fmt::format("{:.3f},{:.3f},{:.3f}", p->x, p->y, p->yaw) : "-";
}

void print_table(const std::vector<Placement>& rows) {
  struct Row {
    std::array<std::string, 8> c;
  };
  std::vector<Row> out;
  out.push_back({{"episode", "object", "type", "arm", "from", "from x,y,yaw", "to", "to x,y,yaw"}});
  for (const auto& p : rows) {
    std::string ep =
        p.episode.empty() ? fmt::format("{}:{}", p.source, p.source_row.value_or(0)) : p.episode;
    out.push_back({{ep, p.object.empty() ? "-" : p.object, p.type, p.arm.empty() ? "-" : p.arm,
                    p.from_location.value_or("-"), cell_pose(p.from), p.to_location.value_or("-"),
                    cell_pose(p.to) + (p.complete ? "" : "  (incomplete)")}});
  }
  std::array<size_t, 8> w{};
  for (const auto& r : out)
    for (size_t c = 0; c < 8; ++c) w[c] = std::max(w[c], r.c[c].size());
  for (const auto& r : out) {
    std::string line;
    for (size_t c = 0; c < 8; ++c) {
      line += c + 1 < 8 ? fmt::format("{:<{}}  ", r.c[c], w[c]) : r.c[c];
    }
    fmt::print("{}\n", line);
  }
  size_t incomplete = 0;
  for (const auto& p : rows) incomplete += p.complete ? 0 : 1;
  fmt::print("{} placements, {} incomplete\n", rows.size(), incomplete);
}

const placekb::cli::Registrar reg{
    "placements", "List placements (extracted from episodes and imported from CSV)",
    [](CLI::App& sub) {
      struct Opts {
        bool csv = false, json = false, complete = false;
        std::string episode, type;
      };
      auto o = std::make_shared<Opts>();
      auto* csv = sub.add_flag("--csv", o->csv, "Write the thesis CSV format (SPEC 1.4)");
      auto* json = sub.add_flag("--json", o->json, "Write JSON");
      csv->excludes(json);
      sub.add_option("--episode", o->episode, "Only this episode");
      sub.add_option("--type", o->type, "Only this object type (a VR type or an alias, e.g. bowl)");
      sub.add_flag("--complete", o->complete, "Only complete placements");
      return [o](const placekb::cli::Context& ctx) {
        auto store = placekb::cli::open_store(ctx.db_path, placekb::cli::Access::Read);
        placekb::reasoner::refresh_placements(store);
        placekb::db::PlacementFilter f;
        if (!o->episode.empty()) f.episode = o->episode;
        if (!o->type.empty()) f.type = o->type;
        f.complete_only = o->complete;
        if (o->csv) {
          placekb::reasoner::export_csv(store, std::cout, f);
          std::cout.flush();
        } else if (o->json) {
          print_json(placekb::db::list_placements(store, f));
        } else {
          print_table(placekb::db::list_placements(store, f));
        }
        return 0;
      };
    }};

}  // namespace
