// `placekb sample TYPE [--placed TYPE:X,Y[,YAW]]... [-n N] [--seed S] [--spread F]
//  [--storage] [--model thesis|arrangement] [--kitchen..--table..]
//  [--weights learned|uniform] [--json]`:
// N seeded poses from the costmap of TYPE (SPEC §5: component by weight, its normal and
// von Mises, deviations scaled by --spread): a comment line "# type: cup -> GlassRound
// ..." naming the VR type used, then one "x y yaw" line each. With the arrangement model
// (the default once learned) every pose avoids the placed objects' footprints
// (learner::sample_avoiding; a pose that finds no room after its tries ends the list). An
// empty costmap prints no poses and says so on stderr (exit 0: the query succeeded,
// nothing is left). --json: {"type", "requested", "candidates", "key", "role", "model",
// "spread", "poses": [{"x","y","yaw"}...]}.
#include <fmt/format.h>

#include <memory>

#include "cli/command.h"
#include "cli/costmap_options.h"
#include "cli/validators.h"
#include "db/store.h"
#include "learner/placement_query.h"
#include "learner/sampling.h"

namespace {

using namespace placekb;

struct Options {
  std::string type;
  std::vector<std::string> placed;
  cli::KeyOptions key;
  int64_t n = 10;
  uint64_t seed = 0;
  double spread = 1.0;
  std::string weights = "learned";
  bool json = false;
  cli::ModelOption model;
};

const cli::Registrar reg{
    "sample", "Seeded placement poses (x y yaw) for TYPE given placed objects", [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("TYPE", o->type, "Object type: a VR type or an alias (spoon)")->required();
      cli::add_placed_option(sub, o->placed);
      sub.add_option("-n", o->n, "How many poses")
          ->check(cli::int_range<int64_t>(0, cli::kMaxSamplesLimit));
      sub.add_option("--seed", o->seed, "Random seed (same seed, same poses)")
          ->check(cli::seed_range());
      sub.add_option("--spread", o->spread,
                     "Scale every component's standard deviations (and its yaw's) by F in "
                     "(0, 1]; components are still chosen by weight (default 1: the costmap's "
                     "own density)")
          ->check(cli::spread_range());
      sub.add_option("--weights", o->weights, "learned (renormalised) or uniform")
          ->check(CLI::IsMember({"learned", "uniform"}));
      sub.add_flag("--json", o->json, "JSON output");
      o->key.add(sub);
      o->model.add(sub);
      return [o](const cli::Context& ctx) {
        auto placed = cli::parse_placed(o->placed);
        auto store = cli::open_store(ctx.db_path, cli::Access::Read);
        learner::PlacementEngine engine(store);
        const learner::Key key = engine.resolve_key(o->key.filter());
        const auto a = engine.query({o->type, key, o->key.role(), std::move(placed),
                                     o->model.choice(), learner::parse_weights(o->weights)});
        const learner::TypeResolution& resolution = a.resolution;
        const learner::Role role = a.role;
        const std::string model = learner::model_name(a.model);
        std::vector<learner::Pose> poses;
        if (a.components.empty()) {
          fmt::print(stderr, "empty costmap for {}: no {} is left\n", a.type,
                     a.has_keepout ? "seat" : "component");
        } else {
          learner::Sampler smp(o->seed);
          for (int64_t i = 0; i < o->n; ++i) {
            auto p = learner::sample_pose(a, smp, o->spread);
            if (!p) {  // only a keep-out leaves no room
              fmt::print(stderr, "no pose for {} avoids the placed objects after {} tries\n",
                         a.type, learner::kMaxTries);
              break;
            }
            poses.push_back(*p);
          }
        }
        if (o->json) {
          std::string out = fmt::format(
              R"({{"type":{},{},"key":{},"role":"{}","model":"{}","spread":{},"poses":[)",
              cli::json_string(resolution.type), cli::json_resolution(resolution),
              cli::json_key(key), learner::role_name(role), model, o->spread);
          for (size_t i = 0; i < poses.size(); ++i)
            out += fmt::format(R"({}{{"x":{},"y":{},"yaw":{}}})", i ? "," : "", poses[i].x,
                               poses[i].y, poses[i].yaw);
          fmt::print("{}]}}\n", out);
        } else {
          fmt::print("# type: {} ({}, model {})\n", cli::resolution_text(resolution),
                     learner::role_name(role), model);
          for (const auto& p : poses) fmt::print("{:.5f} {:.5f} {:.5f}\n", p.x, p.y, p.yaw);
        }
        return 0;
      };
    }};

}  // namespace
