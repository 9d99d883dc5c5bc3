// `placekb remove --episode E... | --import NAME... [--json]`: deletes on purpose (SPEC §11)
// and says what it deleted:
// - an episode with everything it owns (entities, events, their links, pose samples and
//   the placements extracted from it; db/schema.cpp's ON DELETE CASCADE);
// - an import's rows (NAME as `import-csv` printed it; `placekb stats` lists them).
// All given names must exist: when any is not stored, nothing is removed and the error
// names the unknown ones and lists every stored episode (import) name. Models are derived data and
// are left as they are: `learn` refits them from what is left (with --replace when some no longer
// have enough placements).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/json.h"
#include "db/placements.h"
#include "db/poses.h"
#include "db/store.h"
#include "learner/model.h"

namespace {

using namespace placekb;
using cli::json_string;

struct Options {
  std::vector<std::string> episodes, imports;
  bool json = false;
};

struct Removed {
  std::string what, name;  // "episode" / "import", its name
  int64_t events = 0, entities = 0, samples = 0, placements = 0;
};

int64_t count(const db::Store& store, const char* sql, int64_t id) {
  auto q = store.prepare(sql);
  q.bind(1, id);
  q.step();
  return q.int64(0);
}

// Every stored episode name, in ingest order, and every import name.
std::vector<std::string> episode_names(const db::Store& store) {
  std::vector<std::string> out;
  auto all = store.prepare("SELECT name FROM episodes ORDER BY id");
  while (all.step()) out.push_back(all.text(0));
  return out;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string joined(const std::vector<std::string>& v) {
  return v.empty() ? std::string("none") : fmt::format("{}", fmt::join(v, ", "));
}

// Error(NotFound) when any of the names is not stored, before anything is deleted: the
// message names each unknown one and lists every stored name of its kind (the store as it
// is, since nothing was removed), so a typo in one name never leaves a half-done removal.
void require_known(const db::Store& store, const Options& o) {
  const std::vector<std::string> episodes = episode_names(store);
  std::vector<std::string> bad_episodes, bad_imports;
  for (const auto& e : o.episodes)
    if (!contains(episodes, e) && !contains(bad_episodes, e)) bad_episodes.push_back(e);
  const auto imports = db::list_imports(store);
  std::vector<std::string> import_names;
  for (const auto& i : imports) import_names.push_back(i.name);
  for (const auto& i : o.imports)
    if (!contains(import_names, i) && !contains(bad_imports, i)) bad_imports.push_back(i);
  if (bad_episodes.empty() && bad_imports.empty()) return;
  auto quoted = [](const std::vector<std::string>& v) {
    std::vector<std::string> q;
    for (const auto& s : v) q.push_back("'" + s + "'");
    return fmt::format("{}", fmt::join(q, ", "));
  };
  std::string msg = "nothing was removed: ";
  if (!bad_episodes.empty())
    msg += fmt::format("no episode named {} (the stored episodes: {})", quoted(bad_episodes),
                       joined(episodes));
  if (!bad_imports.empty()) {
    std::vector<std::string> known;
    for (const auto& i : imports)
      known.push_back(fmt::format("{} ({} placements)", i.name, i.rows));
    msg += fmt::format("{}no import named {} (the stored imports: {})",
                       bad_episodes.empty() ? "" : "; ", quoted(bad_imports), joined(known));
  }
  throw Error(Error::Kind::NotFound, msg);
}

// Deletes episode `name` (known to be stored: require_known) and what it owns. The
// episodes row is the ingest writer's (docs/architecture.md); deleting it removes the rest
// through the schema's cascades.
Removed remove_episode(const db::Store& store, const std::string& name) {
  auto find = store.prepare("SELECT id FROM episodes WHERE name = ?1");
  find.bind(1, name);
  if (!find.step()) throw Error(Error::Kind::Internal, "episode " + name + " vanished");
  const int64_t id = find.int64(0);
  Removed r{"episode", name};
  r.events = count(store, "SELECT count(*) FROM events WHERE episode_id = ?1", id);
  r.entities = count(store, "SELECT count(*) FROM entities WHERE episode_id = ?1", id);
  r.samples = db::count_episode_samples(store, id);
  r.placements = db::delete_episode_placements(store, id);
  auto del = store.prepare("DELETE FROM episodes WHERE id = ?1");
  del.bind(1, id).run();
  return r;
}

Removed remove_import(const db::Store& store, const std::string& name) {
  Removed r{"import", name};
  r.placements = db::delete_imported_placements(store, name);
  return r;
}

const cli::Registrar reg{
    "remove", "Delete episodes or CSV imports on purpose, and say what was deleted",
    [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("--episode", o->episodes,
                     "An episode to delete, with its events, entities, pose samples and "
                     "placements (repeatable)");
      sub.add_option("--import", o->imports,
                     "A CSV import to delete, by the name import-csv printed (repeatable)");
      sub.add_flag("--json", o->json, "Machine-readable output");
      return [o](const cli::Context& ctx) {
        if (o->episodes.empty() && o->imports.empty())
          throw Error(Error::Kind::Usage, "give --episode E or --import NAME (see --help)");
        auto store = placekb::cli::open_store(ctx.db_path, placekb::cli::Access::Write);
        std::vector<Removed> removed;
        {
          db::Transaction tx(store);  // all or nothing
          require_known(store, *o);
          std::set<std::string> episodes, imports;  // a name given twice is removed once
          for (const auto& e : o->episodes)
            if (episodes.insert(e).second) removed.push_back(remove_episode(store, e));
          for (const auto& i : o->imports)
            if (imports.insert(i).second) removed.push_back(remove_import(store, i));
          tx.commit();
        }
        const bool models = !learner::stored_keys(store).empty();
        if (o->json) {
          std::string out = "{\"removed\":[";
          for (size_t i = 0; i < removed.size(); ++i) {
            const auto& r = removed[i];
            out += fmt::format(R"({}{{"{}":{},"placements":{})", i ? "," : "", r.what,
                               json_string(r.name), r.placements);
            if (r.what == "episode")
              out += fmt::format(R"(,"events":{},"entities":{},"pose_samples":{})", r.events,
                                 r.entities, r.samples);
            out += "}";
          }
          fmt::print("{}],\"models_unchanged\":{}}}\n", out, models ? "true" : "false");
          return 0;
        }
        for (const auto& r : removed) {
          if (r.what == "episode")
            fmt::print(
                "removed episode {}: {} events, {} entities, {} pose samples, {} placements\n",
                r.name, r.events, r.entities, r.samples, r.placements);
          else
            fmt::print("removed import {}: {} placements\n", r.name, r.placements);
        }
        if (models)
          fmt::print(
              "the learned models are derived data and were left as they are: `placekb learn` "
              "refits them from the placements left (with --replace where a type no longer has "
              "enough)\n");
        return 0;
      };
    }};

}  // namespace
