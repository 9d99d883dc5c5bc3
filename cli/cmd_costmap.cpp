// `placekb costmap TYPE [--placed TYPE:X,Y]... [--storage] [--kitchen..--table..]
//  [--resolution R] [--weights learned|uniform] [--json] [--png FILE] [--svg FILE]`:
// the SPEC §5 placement query. Prints the returned components as a table; --json gives
// the full costmap with its grid; --png/--svg draw it (learner/render.h).
#include <fmt/format.h>

#include <memory>

#include "cli/command.h"
#include "cli/costmap_options.h"
#include "cli/validators.h"
#include "db/store.h"
#include "learner/costmap.h"
#include "learner/grid.h"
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
  std::string png, svg;
  int samples = 16;
  uint64_t seed = 0;
};

void print_table(const learner::Costmap& cm) {
  fmt::print("{} ({}) on {}  [{}/{}/{}/{}]\n", cm.type, learner::role_name(cm.role),
             cm.surface.value_or("?"), cm.key.kitchen, cm.key.human, cm.key.context, cm.key.table);
  fmt::print("type: {}\n", cli::resolution_text(cm.resolution));
  std::string rule = learner::rule_name(cm.rule);
  if (cm.rule == learner::CostmapRule::Relation) rule += " via " + cm.anchor;
  fmt::print("rule: {}\n", rule);
  for (const auto& p : cm.placed)
    fmt::print("placed: {} at ({}, {}) covers component {}\n", p.type, p.x, p.y, p.covers);
  for (const auto& n : cm.ignored) fmt::print("ignored: {} (no model)\n", n);
  if (cm.components.empty()) {
    fmt::print("empty costmap: no component is left\n");
    return;
  }
  fmt::print("{:>5} {:>7} {:>9} {:>9} {:>10} {:>10} {:>10} {:>7} {:>8}\n", "index", "weight",
             "mean_x", "mean_y", "cov_xx", "cov_xy", "cov_yy", "yaw_mu", "kappa");
  for (const auto& c : cm.components) {
    fmt::print("{:>5} {:>7.4f} {:>9.4f} {:>9.4f} {:>10.3e} {:>10.3e} {:>10.3e} {:>7.3f} {:>8.2f}\n",
               c.index, c.weight, c.mean.x(), c.mean.y(), c.cov(0, 0), c.cov(0, 1), c.cov(1, 1),
               c.yaw_mu, c.yaw_kappa);
  }
}

const cli::Registrar reg{
    "costmap", "Placement costmap for TYPE given placed objects (SPEC 5)", [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("TYPE", o->type, "Object type: a VR type or an alias (spoon)")->required();
      sub.add_option("--placed", o->placed, "An object already placed, TYPE:X,Y (repeatable)");
      o->key.add(sub);
      sub.add_option("--resolution", o->resolution, "Grid cell size in metres")
          ->check(cli::positive_number());
      sub.add_option("--weights", o->weights, "learned (renormalised) or uniform")
          ->check(CLI::IsMember({"learned", "uniform"}));
      sub.add_flag("--json", o->json, "The full costmap with its grid as JSON");
      sub.add_option("--png", o->png, "Draw the costmap to this PNG file");
      sub.add_option("--svg", o->svg, "Draw the costmap to this SVG file");
      sub.add_option("--samples", o->samples, "Yaw arrows in the picture")
          ->check(cli::int_range(0, 100000));
      sub.add_option("--seed", o->seed, "Seed of the pictured samples")->check(cli::seed_range());
      return [o](const cli::Context& ctx) {
        auto placed = cli::parse_placed(o->placed);
        auto store = cli::open_store(ctx.db_path, cli::Access::Read);
        learner::CostmapEngine engine(store);
        learner::CostmapQuery q{o->type, engine.resolve_key(o->key.filter()), o->key.role(),
                                std::move(placed), learner::parse_weights(o->weights)};
        auto cm = engine.query(q);
        const bool need_grid = o->json || !o->png.empty() || !o->svg.empty();
        learner::Grid grid;
        if (need_grid) grid = learner::make_grid(cm, o->resolution);
        learner::RenderOptions ro;
        ro.samples = o->samples;
        ro.seed = o->seed;
        if (!o->png.empty()) learner::render_png(cm, grid, o->png, ro);
        if (!o->svg.empty()) learner::render_svg(cm, grid, o->svg, ro);
        if (o->json)
          fmt::print("{}\n", cli::json_costmap(cm, &grid));
        else
          print_table(cm);
        return 0;
      };
    }};

}  // namespace
