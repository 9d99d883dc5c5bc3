// `placekb demo [--dir DIR] [--episodes N] [--seed S]`: the whole pipeline in seconds.
// Generates synthetic demonstrations (DIR/episodes, rewritten), ingests them into a fresh
// store (DIR/demo.db, recreated), learns the placement models, answers the SPEC §5 query
// "where does the spoon go, given a bowl on the table" and draws that costmap
// (DIR/spoon_costmap.png). scripts/demo.sh (make demo) then runs examples/set_table.pl on
// the same store.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include "cli/command.h"
#include "db/store.h"
#include "generator/generator.h"
#include "ingest/ingest.h"
#include "learner/costmap.h"
#include "learner/grid.h"
#include "learner/learn.h"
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
};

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
  fs::create_directories(dir);
  fs::remove_all(episodes);
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(db.string() + suffix);

  // 1. Demonstrations.
  generator::GenOptions go;
  go.out_dir = episodes.string();
  go.episodes = o.episodes;
  go.seed = o.seed;
  const auto truth = generator::generate(go);
  fmt::print("1. generate: {} synthetic VR episodes ({} pose samples) in {}  [{:.2f} s]\n",
             truth.episodes.size(), truth.samples, episodes.string(), sw.lap());

  // 2. Ingest.
  auto store = cli::open_store(db.string(), cli::Access::Create);
  ingest::Options io;
  const auto rep = ingest::ingest_paths(store, {episodes.string()}, io);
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
      "   (the same as: placekb --db {} costmap spoon --placed bowl:{},{})\n",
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
  const auto grid = learner::make_grid(cm);
  learner::RenderOptions ro;
  ro.seed = o.seed;
  learner::render_png(cm, grid, png.string(), ro);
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
                     "Working directory (its episodes/ and demo.db are recreated)");
      sub.add_option("--episodes", o->episodes, "Episodes to generate")
          ->check(CLI::Range(1, 100000));
      sub.add_option("--seed", o->seed, "Seed of the demonstrations and samples");
      return [o](const cli::Context&) { return run(*o); };
    }};

}  // namespace
