// `placekb stats [--json]`: what the store holds. Totals, then per (kitchen, human,
// context, table): episodes, pose samples, entities by kind and by class, events by type;
// then the CSV imports by name (the names `placekb remove --import` takes).
#include <fmt/format.h>

#include <map>
#include <string>
#include <tuple>

#include "cli/command.h"
#include "cli/json.h"
#include "db/placements.h"
#include "db/store.h"

namespace {

using placekb::cli::json_string;

using Key = std::tuple<std::string, std::string, std::string, std::string>;
using Counts = std::map<std::string, int64_t>;

struct Group {
  int64_t episodes = 0, samples = 0, entities = 0, events = 0;
  Counts by_kind, by_class, by_type;
};

std::string json_counts(const Counts& c) {
  std::string out = "{";
  bool first = true;
  for (const auto& [k, v] : c) {
    out += fmt::format("{}{}:{}", first ? "" : ",", json_string(k), v);
    first = false;
  }
  return out + "}";
}

std::string json_group(const Group& g) {
  return fmt::format(
      "\"episodes\":{},\"entities\":{},\"events\":{},\"pose_samples\":{},"
      "\"entities_by_kind\":{},\"entities_by_class\":{},\"events_by_type\":{}",
      g.episodes, g.entities, g.events, g.samples, json_counts(g.by_kind), json_counts(g.by_class),
      json_counts(g.by_type));
}

void print_counts(const char* title, const Counts& c, const char* indent) {
  if (c.empty()) return;
  fmt::print("{}{}:\n", indent, title);
  size_t w = 0;
  for (const auto& [k, v] : c) w = std::max(w, k.size());
  for (const auto& [k, v] : c) fmt::print("{}  {:<{}}  {}\n", indent, k, w, v);
}

const placekb::cli::Registrar reg{
    "stats", "Counts of episodes, entities, events and pose samples", [](CLI::App& sub) {
      auto json = std::make_shared<bool>(false);
      sub.add_flag("--json", *json, "Machine-readable output");
      return [json](const placekb::cli::Context& ctx) {
        auto store = placekb::cli::open_store(ctx.db_path, placekb::cli::Access::Read);
        std::map<Key, Group> groups;
        Group total;
        auto key_of = [](const placekb::db::Statement& s) {
          return Key{s.text(0), s.text(1), s.text(2), s.text(3)};
        };
        const char* kcols = "ep.kitchen, ep.human, ep.context, ep.table_name";
        {
          auto q = store.prepare(
              fmt::format("SELECT {}, count(*) FROM episodes ep GROUP BY 1,2,3,4", kcols));
          while (q.step()) {
            groups[key_of(q)].episodes = q.int64(4);
            total.episodes += q.int64(4);
          }
        }
        {
          auto q = store.prepare(fmt::format(
              "SELECT {}, coalesce(sum(c.n),0) FROM pose_chunks c JOIN entities en ON en.pk = "
              "c.entity_pk JOIN episodes ep ON ep.id = en.episode_id GROUP BY 1,2,3,4",
              kcols));
          while (q.step()) {
            groups[key_of(q)].samples = q.int64(4);
            total.samples += q.int64(4);
          }
        }
        {
          auto q = store.prepare(fmt::format(
              "SELECT {}, en.kind, en.class, count(*) FROM entities en JOIN episodes ep ON "
              "ep.id = en.episode_id GROUP BY 1,2,3,4,5,6",
              kcols));
          while (q.step()) {
            Group& g = groups[key_of(q)];
            int64_t n = q.int64(6);
            for (Group* x : {&g, &total}) {
              x->by_kind[q.text(4)] += n;
              x->by_class[q.text(5)] += n;
              x->entities += n;
            }
          }
        }
        {
          auto q = store.prepare(
              fmt::format("SELECT {}, ev.type, count(*) FROM events ev JOIN episodes ep ON ep.id = "
                          "ev.episode_id GROUP BY 1,2,3,4,5",
                          kcols));
          while (q.step()) {
            Group& g = groups[key_of(q)];
            int64_t n = q.int64(5);
            for (Group* x : {&g, &total}) {
              x->by_type[q.text(4)] += n;
              x->events += n;
            }
          }
        }
        const auto imports = placekb::db::list_imports(store);
        if (*json) {
          std::string out = "{" + json_group(total) + ",\"imports\":[";
          for (size_t i = 0; i < imports.size(); ++i)
            out += fmt::format("{}{{\"name\":{},\"placements\":{}}}", i ? "," : "",
                               json_string(imports[i].name), imports[i].rows);
          out += "],\"keys\":[";
          bool first = true;
          for (const auto& [k, g] : groups) {
            out += fmt::format("{}{{\"kitchen\":{},\"human\":{},\"context\":{},\"table\":{},{}}}",
                               first ? "" : ",", json_string(std::get<0>(k)),
                               json_string(std::get<1>(k)), json_string(std::get<2>(k)),
                               json_string(std::get<3>(k)), json_group(g));
            first = false;
          }
          fmt::print("{}]}}\n", out);
          return 0;
        }
        fmt::print("{} episodes, {} entities, {} events, {} pose samples\n", total.episodes,
                   total.entities, total.events, total.samples);
        for (const auto& [k, g] : groups) {
          fmt::print("\nkitchen {}, human {}, context {}, table {}:\n", std::get<0>(k),
                     std::get<1>(k), std::get<2>(k), std::get<3>(k));
          fmt::print("  {} episodes, {} entities, {} events, {} pose samples\n", g.episodes,
                     g.entities, g.events, g.samples);
          print_counts("entities by kind", g.by_kind, "  ");
          print_counts("entities by class", g.by_class, "  ");
          print_counts("events by type", g.by_type, "  ");
        }
        if (!imports.empty()) {
          fmt::print("\n{} CSV import{}:\n", imports.size(), imports.size() == 1 ? "" : "s");
          for (const auto& i : imports) fmt::print("  {}  {} placements\n", i.name, i.rows);
        }
        return 0;
      };
    }};

}  // namespace
