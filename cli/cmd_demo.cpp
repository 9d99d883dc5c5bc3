// `placekb demo [--dir DIR] [--episodes N] [--seed S] [--replace]`: the whole pipeline in
// seconds. Generates synthetic demonstrations (DIR/episodes), ingests them into a fresh
// store (DIR/demo.db), learns the placement models, answers the query "where does the
// spoon go, given a bowl on the table" as `placekb costmap` does (the arrangement model,
// SPEC §8, the default once learned), with the command that reproduces that answer, and
// draws it (DIR/spoon_costmap.png). scripts/demo.sh (make demo) then runs
// examples/set_table.pl on the same store. The demo uses no store given by --db.
//
// Data safety (SPEC §11, base/output_file.h): the demo writes into a directory it made
// (missing or empty before, then marked by DIR/.placekb-demo, which lists the files the
// demo wrote); a directory that holds anything else is refused unless --replace. It
// deletes only files it wrote (those the marker lists) and overwrites only its own file
// names; it says which files of an earlier run or of the user's it replaced.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "base/output_file.h"
#include "cli/command.h"
#include "cli/costmap_options.h"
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

// The marker of a directory the demo made (base/output_file.h).
constexpr const char* kMarker = ".placekb-demo";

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

// s as one shell word: quoted when it holds anything but letters, digits and "_./-".
std::string shell_word(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '/' ||
           c == '-';
  });
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Prints a line of the directory's report, as step 0.
void print_dir_line(const std::string& line) {
  if (!line.empty()) fmt::print("0. dir:      {}\n", line);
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

int run(const Options& o) {
  Stopwatch sw;
  const fs::path dir = o.dir;
  const fs::path episodes = dir / "episodes";
  const fs::path db = dir / "demo.db";
  const fs::path png = dir / "spoon_costmap.png";
  const output::MarkedDir marked{dir, kMarker, "demo", "--dir"};
  // A demo directory from a placekb before the marker holds only the demo's own file
  // names, so nothing of the user's is at stake: nothing is deleted, the demo's files are
  // rewritten.
  for (const auto& line : output::prepare_dir(marked, o.replace, earlier_demo))
    print_dir_line(line);

  // What this run writes: the episodes' files, the store, the picture.
  generator::GenOptions go;
  go.out_dir = episodes.string();
  go.episodes = o.episodes;
  go.seed = o.seed;
  std::vector<std::string> files;
  std::vector<std::string> episode_files;
  for (const auto& name : generator::episode_names(go.episodes)) {
    for (const char* kind : {"EventData_", "RawData_"}) {
      const std::string f = fmt::format("episodes/{}{}.json", kind, name);
      files.push_back(f);
      episode_files.push_back((dir / f).string());
    }
  }
  for (const char* f : {"demo.db", "demo.db-wal", "demo.db-shm", "spoon_costmap.png"})
    files.push_back(f);
  print_dir_line(output::note_existing(marked, files));
  output::write_marker(marked, files);  // first: an interrupted run is cleaned up next time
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

  // 4. The query: a bowl stands at its most popular place; where does the spoon go? Asked
  // as `placekb costmap` asks it (the default model: the arrangement model once learned,
  // SPEC §8) and printed as it prints it, so the command shown reproduces the answer.
  learner::PlacementEngine engine(store);
  const learner::Key key = engine.resolve_key({});
  const auto bowls = engine.query({"bowl",
                                   key,
                                   learner::Role::Destination,
                                   {},
                                   learner::ModelChoice::Default,
                                   learner::Weights::Learned});
  const learner::Component* top = nullptr;
  for (const auto& c : bowls.components)
    if (!top || c.weight > top->weight) top = &c;
  if (!top) throw Error(Error::Kind::NotFound, "demo: no bowl model was learned");
  const double bx = std::round(top->mean.x() * 1000) / 1000;
  const double by = std::round(top->mean.y() * 1000) / 1000;
  const auto answer = engine.query({"spoon",
                                    key,
                                    learner::Role::Destination,
                                    {{"bowl", bx, by, std::nullopt}},
                                    learner::ModelChoice::Default,
                                    learner::Weights::Learned});
  const std::string placed = fmt::format("--placed bowl:{},{}", bx, by);
  fmt::print(
      "4. query:    where does the spoon go, with a bowl at ({:.3f}, {:.3f})?  [{:.3f} s]\n"
      "   (the same as: placekb --db {} costmap spoon {})\n",
      bx, by, sw.lap(), shell_word(db.string()), placed);
  std::istringstream text(cli::answer_text(answer));
  for (std::string l; std::getline(text, l);) fmt::print("   {}\n", l);
  learner::Sampler sampler(o.seed);
  std::vector<learner::Pose> poses;
  for (int i = 0; i < 3; ++i)
    if (auto p = learner::sample_pose(answer, sampler)) poses.push_back(*p);
  fmt::print(
      "   {} sampled spoon poses (the same as: placekb --db {} sample spoon {} -n 3 --seed {}):\n",
      poses.size(), shell_word(db.string()), placed, o.seed);
  for (const auto& p : poses) fmt::print("   {:.5f} {:.5f} {:.5f}\n", p.x, p.y, p.yaw);

  // 5. The picture of that answer.
  const auto grid = learner::make_grid(answer);
  learner::RenderOptions ro;
  ro.seed = o.seed;
  learner::render_png(answer, grid, png.string(), ro);
  fmt::print("5. picture:  {} ({} x {} cells of {} m)  [{:.2f} s]\n", png.string(), grid.cols,
             grid.rows, grid.resolution, sw.lap());
  fmt::print("   try: placekb --db {} evaluate\n", shell_word(db.string()));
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
    },
    "it makes its own store, DIR/demo.db, in the directory that --dir names (default "
    "placekb-demo)"};

}  // namespace
