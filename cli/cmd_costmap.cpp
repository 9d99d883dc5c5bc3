// `placekb costmap TYPE [--placed TYPE:X,Y[,YAW]]... [--model thesis|arrangement]
//  [--storage] [--kitchen..--table..] [--resolution R] [--weights learned|uniform] [--json]
//  [--png FILE] [--svg FILE]`: the placement query, SPEC §5 (model thesis) or §8 (model
// arrangement, the default once learned). Prints the returned components as a table;
// --json gives the full costmap with its grid; --png/--svg draw it (learner/render.h).
#include <fmt/format.h>

#include <memory>
#include <set>

#include "cli/command.h"
#include "cli/costmap_options.h"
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
  std::string png, svg;
  int samples = 16;
  uint64_t seed = 0;
  cli::ModelOption model;
};

void print_answer(const learner::PlacementAnswer& a) {
  const bool arr = a.model == learner::AnsweringModel::Arrangement;
  fmt::print("{} ({}{}) on {}  [{}/{}/{}/{}]\n", a.type, learner::role_name(a.role),
             arr ? ", arrangement model" : "", a.surface.value_or("?"), a.key.kitchen, a.key.human,
             a.key.context, a.key.table);
  fmt::print("type: {}\n", cli::resolution_text(a.resolution));
  fmt::print("rule: {}{}\n", a.rule, a.anchor.empty() ? "" : " via " + a.anchor);
  for (const auto& p : a.placed) {
    if (!arr)
      fmt::print("placed: {} at ({}, {}) covers component {}\n", p.type, p.x, p.y, p.covers);
    else if (p.covers >= 0)
      fmt::print("placed: {} at ({}, {}) at seat {}\n", p.type, p.x, p.y, p.covers);
    else
      fmt::print("placed: {} at ({}, {}) on the table\n", p.type, p.x, p.y);
  }
  for (const auto& k : a.keepout)
    fmt::print("keep-out: {} at ({}, {}{})\n", k.type, k.x, k.y,
               k.yaw ? fmt::format(", yaw {}", *k.yaw) : "");
  if (arr) {
    for (const auto& p : a.ignored)
      fmt::print("ignored: {} at ({}, {}) (no seat explains it)\n", p.type, p.x, p.y);
  } else {
    std::set<std::string> names;  // the thesis model ignores names without a model
    for (const auto& p : a.ignored) names.insert(p.type);
    for (const auto& n : names) fmt::print("ignored: {} (no model)\n", n);
  }
  if (a.components.empty()) {
    fmt::print("empty costmap: no {} is left\n", arr ? "seat" : "component");
    return;
  }
  fmt::print("{:>5} {}{:>7} {:>9} {:>9} {:>10} {:>10} {:>10} {:>7} {:>8}\n", "index",
             arr ? fmt::format("{:>5} ", "seat") : "", "weight", "mean_x", "mean_y", "cov_xx",
             "cov_xy", "cov_yy", "yaw_mu", "kappa");
  for (size_t i = 0; i < a.components.size(); ++i) {
    const auto& c = a.components[i];
    std::string seat;
    if (arr)
      seat = fmt::format("{:>5} ",
                         a.seat_of[i] < 0 ? std::string("table") : std::to_string(a.seat_of[i]));
    fmt::print(
        "{:>5} {}{:>7.4f} {:>9.4f} {:>9.4f} {:>10.3e} {:>10.3e} {:>10.3e} {:>7.3f} {:>8.2f}\n",
        c.index, seat, c.weight, c.mean.x(), c.mean.y(), c.cov(0, 0), c.cov(0, 1), c.cov(1, 1),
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
      o->model.add(sub);
      return [o](const cli::Context& ctx) {
        auto placed = cli::parse_placed(o->placed);
        auto store = cli::open_store(ctx.db_path, cli::Access::Read);
        learner::PlacementEngine engine(store);
        const auto a = engine.query({o->type, engine.resolve_key(o->key.filter()), o->key.role(),
                                     std::move(placed), o->model.choice(),
                                     learner::parse_weights(o->weights)});
        const bool need_grid = o->json || !o->png.empty() || !o->svg.empty();
        learner::Grid grid;
        if (need_grid) grid = learner::make_grid(a, o->resolution);
        learner::RenderOptions ro;
        ro.samples = o->samples;
        ro.seed = o->seed;
        if (!o->png.empty()) learner::render_png(a, grid, o->png, ro);
        if (!o->svg.empty()) learner::render_svg(a, grid, o->svg, ro);
        if (o->json)
          fmt::print("{}\n", cli::json_answer(a, need_grid ? &grid : nullptr));
        else
          print_answer(a);
        return 0;
      };
    }};

}  // namespace
