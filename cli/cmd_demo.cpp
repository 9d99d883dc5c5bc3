// `placekb demo [--dir DIR] [--episodes N] [--seed S] [--replace]`: the whole pipeline in
// seconds. Generates synthetic demonstrations (DIR/episodes), ingests them into a fresh
// store (DIR/demo.db), learns the placement models, answers the SPEC §5 query "where does
// the spoon go, given a bowl on the table" and draws that costmap (DIR/spoon_costmap.png).
// scripts/demo.sh (make demo) then runs examples/set_table.pl on the same store.
//
// Data safety (SPEC §11): the demo writes into a directory it made (missing or empty
// before, then marked by DIR/.placekb-demo, which lists the files the demo wrote); a
// directory that holds anything else is refused unless --replace. It deletes only files
// it wrote (those the marker lists) and overwrites only its own file names; it says which
// files of an earlier run or of the user's it replaced.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "cli/command.h"
#include "cli/validators.h"
#include "db/store.h"
#include "generator/generator.h"
#include "ingest/ingest.h"
#include "learner/costmap.h"
#include "learner/grid.h"
#include "learner/learn.h"
#include "learner/placement_query.h"
#include "learner/render.h"
#include "learner/sampling.h"
#include "reasoner/placements.h"

namespace {

using namespace placekb;
namespace fs = std::filesystem;

struct Options {
  std::string dir = "placekb-demo";
  int episodes = 36;
  uint64_t seed = 1;
  bool replace = false;
};

// The marker of a directory the demo made: a comment line, then the files the demo wrote
// there, relative to it, one per line.
constexpr const char* kMarker = ".placekb-demo";
constexpr const char* kMarkerHeader =
    "# placekb demo: this directory was made by `placekb demo`, which wrote the files below "
    "and deletes or rewrites only these.";

std::vector<std::string> read_marker(const fs::path& marker) {
  std::ifstream in(marker);
  std::vector<std::string> files;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    // Only plain relative paths inside the directory.
    const fs::path p(line);
    if (p.is_absolute() || line.find("..") != std::string::npos) continue;
    files.push_back(line);
  }
  return files;
}

void write_marker(const fs::path& dir, const std::vector<std::string>& files) {
  const fs::path tmp = dir / (std::string(kMarker) + ".tmp");
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << kMarkerHeader << '\n';
    for (const auto& f : files) out << f << '\n';
    if (!out)
      throw Error(Error::Kind::Internal, fmt::format("demo: cannot write {}", tmp.string()));
  }
  fs::rename(tmp, dir / kMarker);
}

// Whether every entry of dir is a name the demo writes (demo.db and its -wal/-shm,
// spoon_costmap.png, episodes/ holding only EventData_*.json and RawData_*.json files):
// a directory an earlier placekb demo made, before it left a marker.
bool earlier_demo(const fs::path& dir) {
  auto demo_episode = [](const fs::directory_entry& e) {
    const std::string n = e.path().filename().string();
    return e.is_regular_file() && !e.is_symlink() && n.ends_with(".json") &&
           (n.starts_with("EventData_") || n.starts_with("RawData_"));
  };
  bool any = false;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    any = true;
    if (n == "episodes" && e.is_directory() && !e.is_symlink()) {
      for (const auto& f : fs::directory_iterator(e.path()))
        if (!demo_episode(f)) return false;
    } else if (!(e.is_regular_file() && !e.is_symlink() &&
                 (n == "demo.db" || n == "demo.db-wal" || n == "demo.db-shm" ||
                  n == "spoon_costmap.png"))) {
      return false;
    }
  }
  return any;
}

// Makes dir ready for the demo's files: refuses a directory the demo did not make (unless
// replace), deletes what an earlier demo run wrote there (the files its marker lists).
void prepare_dir(const fs::path& dir, bool replace) {
  const fs::path marker = dir / kMarker;
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw Error(Error::Kind::Conflict,
                fmt::format("demo: {} exists and is not a directory", dir.string()));
  const bool ours = fs::exists(marker);
  std::vector<std::string> foreign;
  if (fs::is_directory(dir) && !ours && earlier_demo(dir)) {
    // A demo directory from a placekb before the marker: only the demo's own file names,
    // so nothing of the user's is at stake. Nothing is deleted; the demo's files are
    // rewritten.
    fmt::print("0. dir:      {}: holds only the files of an earlier demo; rewriting them\n",
               dir.string());
    replace = true;
  } else if (fs::is_directory(dir) && !ours) {
    for (const auto& e : fs::directory_iterator(dir)) {
      foreign.push_back(e.path().filename().string());
      if (foreign.size() > 3) break;
    }
    if (!foreign.empty() && !replace) {
      std::sort(foreign.begin(), foreign.end());
      throw Error(
          Error::Kind::Conflict,
          fmt::format("demo: {} was not made by placekb demo (it holds {}{}); choose a new or "
                      "empty --dir, or pass --replace to write the demo's files into it "
                      "(files of the same names are replaced, nothing else is deleted)",
                      dir.string(),
                      fmt::join(foreign.begin(),
                                foreign.begin() + std::min<size_t>(3, foreign.size()), ", "),
                      foreign.size() > 3 ? ", ..." : ""));
    }
  }
  fs::create_directories(dir);
  size_t removed = 0;
  if (ours) {
    // What an earlier run wrote; the user's own files stay.
    for (const auto& f : read_marker(marker)) {
      const fs::path p = dir / f;
      if (fs::is_regular_file(fs::symlink_status(p)) && fs::remove(p, ec)) ++removed;
    }
    if (removed)
      fmt::print("0. dir:      {}: removed the {} files of the previous demo run\n", dir.string(),
                 removed);
  }
  write_marker(dir, {});
}

// The files the demo writes into dir, relative to it; existing ones (written by someone
// else, under --replace) are reported as replaced.
void note_replaced(const fs::path& dir, const std::vector<std::string>& files) {
  std::vector<std::string> there;
  for (const auto& f : files)
    if (fs::exists(fs::symlink_status(dir / f))) there.push_back(f);
  if (there.empty()) return;
  fmt::print("0. dir:      replacing {} existing file{} in {}: {}{}\n", there.size(),
             there.size() == 1 ? "" : "s", dir.string(),
             fmt::join(there.begin(), there.begin() + std::min<size_t>(5, there.size()), ", "),
             there.size() > 5 ? ", ..." : "");
}

class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

void print_components(const learner::Costmap& cm) {
  fmt::print("   {:>5} {:>7} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>7}\n", "index", "weight",
             "mean_x", "mean_y", "sd_x", "sd_y", "corr", "yaw_mu", "kappa");
  for (const auto& c : cm.components) {
    const double sx = std::sqrt(c.cov(0, 0)), sy = std::sqrt(c.cov(1, 1));
    fmt::print("   {:>5} {:>7.3f} {:>9.3f} {:>9.3f} {:>8.3f} {:>8.3f} {:>8.2f} {:>8.3f} {:>7.1f}\n",
               c.index, c.weight, c.mean.x(), c.mean.y(), sx, sy, c.cov(0, 1) / (sx * sy), c.yaw_mu,
               c.yaw_kappa);
  }
}

int run(const Options& o) {
  Stopwatch sw;
  const fs::path dir = o.dir;
  const fs::path episodes = dir / "episodes";
  const fs::path db = dir / "demo.db";
  const fs::path png = dir / "spoon_costmap.png";
  prepare_dir(dir, o.replace);

  // What this run writes: the episodes' files, the store, the picture.
  generator::GenOptions go;
  go.out_dir = episodes.string();
  go.episodes = o.episodes;
  go.seed = o.seed;
  std::vector<std::string> files;
  std::vector<std::string> episode_files;
  for (const auto& e : generator::ground_truth(go).episodes) {
    for (const char* kind : {"EventData_", "RawData_"}) {
      const std::string f = fmt::format("episodes/{}{}.json", kind, e.name);
      files.push_back(f);
      episode_files.push_back((dir / f).string());
    }
  }
  for (const char* f : {"demo.db", "demo.db-wal", "demo.db-shm", "spoon_costmap.png"})
    files.push_back(f);
  note_replaced(dir, files);
  write_marker(dir, files);  // before writing, so that an interrupted run is cleaned up next time
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(db.string() + suffix);

  // 1. Demonstrations.
  const auto truth = generator::generate(go);
  fmt::print("1. generate: {} synthetic VR episodes ({} pose samples) in {}  [{:.2f} s]\n",
             truth.episodes.size(), truth.samples, episodes.string(), sw.lap());

  // 2. Ingest: the files just written (not whatever else episodes/ holds).
  auto store = cli::open_store(db.string(), cli::Access::Create);
  ingest::Options io;
  const auto rep = ingest::ingest_paths(store, episode_files, io);
  uint64_t events = 0, samples = 0;
  for (const auto& e : rep.episodes) {
    events += e.events;
    samples += e.samples;
  }
  fmt::print("2. ingest:   {} episodes, {} events, {} pose samples into {}  [{:.2f} s]\n",
             rep.episodes.size(), events, samples, db.string(), sw.lap());

  // 3. Learn, from the placements of the episodes just ingested.
  reasoner::refresh_placements(store);
  const auto learned = learner::learn(store);
  int dest = 0;
  std::string line, types;
  for (const auto& m : learned.models) {
    if (m.role != learner::Role::Destination) continue;
    ++dest;
    const std::string item = fmt::format("{} (n={}, k={})", m.type, m.n, m.k);
    if (!line.empty() && line.size() + item.size() > 84) {  // wrap for an 88-column terminal
      types += line + ",\n";
      line.clear();
    }
    line += (line.empty() ? "   " : ", ") + item;
  }
  types += line;
  fmt::print("3. learn:    {} models ({} destination), {} relations  [{:.2f} s]\n",
             learned.models.size(), dest, learned.relations, sw.lap());
  fmt::print("   destination models (placements n, components k):\n{}\n", types);

  // 4. The query: a bowl stands at its most popular place; where does the spoon go?
  learner::CostmapEngine engine(store);
  const learner::Key key = engine.resolve_key({});
  const auto bowls =
      engine.query({"bowl", key, learner::Role::Destination, {}, learner::Weights::Learned});
  const learner::Component* top = nullptr;
  for (const auto& c : bowls.components)
    if (!top || c.weight > top->weight) top = &c;
  if (!top) throw Error(Error::Kind::NotFound, "demo: no bowl model was learned");
  const learner::PlacedObject bowl{"bowl", std::round(top->mean.x() * 1000) / 1000,
                                   std::round(top->mean.y() * 1000) / 1000};
  const auto cm =
      engine.query({"spoon", key, learner::Role::Destination, {bowl}, learner::Weights::Learned});
  fmt::print(
      "4. query:    where does the spoon go, with a bowl at ({:.3f}, {:.3f})?  [{:.3f} s]\n"
      "   (the same as: placekb --db {} costmap spoon --placed bowl:{},{} --model thesis)\n",
      bowl.x, bowl.y, sw.lap(), db.string(), bowl.x, bowl.y);
  std::string rule = learner::rule_name(cm.rule);
  if (cm.rule == learner::CostmapRule::Relation) rule += " via " + cm.anchor;
  fmt::print("   spoon = {} on {}, rule: {}; {} of its {} components left:\n", cm.type,
             cm.surface.value_or("?"), rule, cm.components.size(), [&] {
               auto m = learner::load_model(store, key, cm.type, learner::Role::Destination);
               return m ? m->components.size() : 0;
             }());
  print_components(cm);
  const auto poses = learner::sample_poses(cm.components, 3, o.seed);
  fmt::print("   3 sampled spoon poses (seed {}):", o.seed);
  for (const auto& p : poses) fmt::print("  ({:.3f}, {:.3f}, yaw {:.2f})", p.x, p.y, p.yaw);
  fmt::print("\n");

  // 5. The picture.
  // The picture is drawn from the placement query's answer to the same question (the
  // thesis model pinned, as above), which carries the placed bowl's stored footprint.
  learner::PlacementEngine answers(store);
  const auto answer = answers.query({"spoon",
                                     key,
                                     learner::Role::Destination,
                                     {{bowl.type, bowl.x, bowl.y, std::nullopt}},
                                     learner::ModelChoice::Thesis,
                                     learner::Weights::Learned});
  const auto grid = learner::make_grid(answer);
  learner::RenderOptions ro;
  ro.seed = o.seed;
  learner::render_png(answer, grid, png.string(), ro);
  fmt::print("5. picture:  {} ({} x {} cells of {} m)  [{:.2f} s]\n", png.string(), grid.cols,
             grid.rows, grid.resolution, sw.lap());
  fmt::print("   try: placekb --db {} evaluate\n", db.string());
  return 0;
}

const cli::Registrar reg{
    "demo", "Generate, ingest, learn, answer a placement query and draw it, in seconds",
    [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("--dir", o->dir,
                     "Working directory: new, empty, or made by an earlier demo (the demo "
                     "rewrites only its own files there)");
      sub.add_option("--episodes", o->episodes, "Episodes to generate")
          ->check(cli::int_range(1, 100000));
      sub.add_option("--seed", o->seed, "Seed of the demonstrations and samples")
          ->check(cli::seed_range());
      sub.add_flag("--replace", o->replace,
                   "Write into a --dir the demo did not make (files of the demo's names are "
                   "replaced, nothing else is deleted)");
      return [o](const cli::Context&) { return run(*o); };
    }};

}  // namespace
