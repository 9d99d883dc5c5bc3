// `placekb poses [--episode E] [--entity A] [--csv | --json]`: pose samples as rows
// (episode, entity, t, x, y, z, qx, qy, qz, qw), in time order per entity. The store keeps
// samples in chunks (see docs/schema.md); this is how to read them as rows.
#include <fmt/format.h>

#include <optional>
#include <string>

#include "base/error.h"
#include "cli/command.h"
#include "cli/json.h"
#include "db/poses.h"
#include "db/store.h"

namespace {

using placekb::cli::json_string;

struct Args {
  std::optional<std::string> episode, entity;
  bool csv = false, json = false;
};

const placekb::cli::Registrar reg{
    "poses", "Print pose samples as rows t,x,y,z,qx,qy,qz,qw", [](CLI::App& sub) {
      auto a = std::make_shared<Args>();
      sub.add_option("--episode", a->episode, "Only this episode");
      sub.add_option("--entity", a->entity, "Only this entity (actor id)");
      auto* csv = sub.add_flag("--csv", a->csv, "CSV with a header line");
      sub.add_flag("--json", a->json, "One JSON array of objects")->excludes(csv);
      return [a](const placekb::cli::Context& ctx) {
        using placekb::Error;
        auto store = placekb::cli::open_store(ctx.db_path, placekb::cli::Access::Read);
        if (a->episode) {
          auto q = store.prepare("SELECT 1 FROM episodes WHERE name = ?");
          q.bind(1, *a->episode);
          if (!q.step()) {
            throw Error(Error::Kind::NotFound, fmt::format("no episode named '{}'", *a->episode));
          }
        }
        if (a->entity) {
          auto q = store.prepare(
              "SELECT 1 FROM entities en JOIN episodes ep ON ep.id = en.episode_id "
              "WHERE en.name = ?1 AND (?2 IS NULL OR ep.name = ?2)");
          q.bind(1, *a->entity).bind(2, a->episode);
          if (!q.step()) {
            throw Error(Error::Kind::NotFound, fmt::format("no entity named '{}'", *a->entity));
          }
        }
        if (a->csv) fmt::print("episode,entity,t,x,y,z,qx,qy,qz,qw\n");
        if (a->json) fmt::print("[");
        bool first = true;
        std::string buf;
        placekb::db::for_each_pose_row(
            store, a->episode, a->entity, [&](const placekb::db::PoseRow& r) {
              const auto& s = r.s;
              buf.clear();
              if (a->json) {
                fmt::format_to(std::back_inserter(buf),
                               "{}\n{{\"episode\":{},\"entity\":{},\"t\":{},\"x\":{},\"y\":{},"
                               "\"z\":{},\"qx\":{},\"qy\":{},\"qz\":{},\"qw\":{}}}",
                               first ? "" : ",", json_string(r.episode), json_string(r.entity), s.t,
                               s.x, s.y, s.z, s.qx, s.qy, s.qz, s.qw);
              } else if (a->csv) {
                fmt::format_to(std::back_inserter(buf), "{},{},{},{},{},{},{},{},{},{}\n",
                               r.episode, r.entity, s.t, s.x, s.y, s.z, s.qx, s.qy, s.qz, s.qw);
              } else {
                fmt::format_to(std::back_inserter(buf),
                               "{} {} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f}\n",
                               r.episode, r.entity, s.t, s.x, s.y, s.z, s.qx, s.qy, s.qz, s.qw);
              }
              std::fwrite(buf.data(), 1, buf.size(), stdout);
              first = false;
            });
        if (a->json) fmt::print("\n]\n");
        return 0;
      };
    }};

}  // namespace
