// `placekb costmap TYPE [--placed TYPE:X,Y[,YAW]]... [--model thesis|arrangement]
//  [--storage] [--kitchen..--table..] [--resolution R] [--weights learned|uniform] [--json]
//  [--png FILE] [--svg FILE] [--replace]`: the placement query, SPEC §5 (model thesis) or §8 (model
// arrangement, the default once learned). Prints the returned components as a table;
// --json gives the full costmap with its grid; --png/--svg draw it (learner/render.h), into
// a new file or one placekb drew (cli/picture_options.h; other files with --replace).
#include <fmt/format.h>

#include <memory>

#include "cli/command.h"
#include "cli/costmap_options.h"
#include "cli/picture_options.h"
#include "cli/validators.h"
#include "db/store.h"
#include "learner/grid.h"
#include "learner/placement_query.h"
#include "learner/render.h"

namespace {

using namespace placekb;

struct Options {
  std::string type;
  std::vector<std::string> placed;
  cli::KeyOptions key;
  double resolution = learner::kDefaultResolution;
  std::string weights = "learned";
  bool json = false;
  cli::PictureOptions pictures;
  int samples = 16;
  uint64_t seed = 0;
  cli::ModelOption model;
};

const cli::Registrar reg{
    "costmap", "Placement costmap for TYPE given placed objects (SPEC 5)", [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("TYPE", o->type, "Object type: a VR type or an alias (spoon)")->required();
      cli::add_placed_option(sub, o->placed);
      o->key.add(sub);
      sub.add_option("--resolution", o->resolution, "Grid cell size in metres")
          ->check(cli::positive_number());
      sub.add_option("--weights", o->weights, "learned (renormalised) or uniform")
          ->check(CLI::IsMember({"learned", "uniform"}));
      sub.add_flag("--json", o->json, "The full costmap with its grid as JSON");
      o->pictures.add(sub, "the costmap");
      sub.add_option("--samples", o->samples, "Yaw arrows in the picture")
          ->check(cli::int_range(0, 100000));
      sub.add_option("--seed", o->seed, "Seed of the pictured samples")->check(cli::seed_range());
      o->model.add(sub);
      return [o](const cli::Context& ctx) {
        auto placed = cli::parse_placed(o->placed);
        const auto replaced = o->pictures.check(ctx);
        auto store = cli::open_store(ctx.db_path, cli::Access::Read);
        learner::PlacementEngine engine(store);
        const auto a = engine.query({o->type, engine.resolve_key(o->key.filter()), o->key.role(),
                                     std::move(placed), o->model.choice(),
                                     learner::parse_weights(o->weights)});
        const bool need_grid = o->json || o->pictures.any();
        learner::Grid grid;
        if (need_grid) grid = learner::make_grid(a, o->resolution);
        learner::RenderOptions ro;
        ro.samples = o->samples;
        ro.seed = o->seed;
        if (!o->pictures.png.empty()) learner::render_png(a, grid, o->pictures.png, ro);
        if (!o->pictures.svg.empty()) learner::render_svg(a, grid, o->pictures.svg, ro);
        cli::PictureOptions::print_report("costmap", replaced);
        if (o->json)
          fmt::print("{}\n", cli::json_answer(a, need_grid ? &grid : nullptr));
        else
          fmt::print("{}", cli::answer_text(a));
        return 0;
      };
    }};

}  // namespace
