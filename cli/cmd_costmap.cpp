// `placekb costmap TYPE [--placed TYPE:X,Y[,YAW]]... [--model thesis|arrangement]
//  [--storage] [--kitchen..--table..] [--resolution R] [--weights learned|uniform] [--json]
//  [--png FILE] [--svg FILE]`: the placement query, SPEC §5 (model thesis) or §8 (model
// arrangement, the default once learned). Prints the returned components as a table;
// --json gives the full costmap with its grid; --png/--svg draw it (learner/render.h).
#include <fmt/format.h>

#include <memory>

#include "cli/command.h"
#include "cli/costmap_options.h"
#include "cli/validators.h"
#include "db/store.h"
#include "learner/arrangement.h"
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
  cli::ModelOption model;
};

void print_arrangement(const learner::ArrangementCostmap& cm, const learner::Key& key) {
  fmt::print("{} (destination, arrangement model)  [{}/{}/{}/{}]\n", cm.type, key.kitchen,
             key.human, key.context, key.table);
  fmt::print("rule: {}\n", cm.rule);
  for (const auto& k : cm.keepout)
    fmt::print("keep-out: {} at ({}, {}{})\n", k.type, k.x, k.y,
               k.yaw ? fmt::format(", yaw {}", *k.yaw) : "");
  for (const auto& p : cm.ignored)
    fmt::print("ignored: {} at ({}, {}) (no seat explains it)\n", p.type, p.x, p.y);
  if (cm.components.empty()) {
    fmt::print("empty costmap: no seat is left\n");
    return;
  }
  fmt::print("{:>5} {:>4} {:>7} {:>9} {:>9} {:>10} {:>10} {:>10} {:>7} {:>8}\n", "index", "seat",
             "weight", "mean_x", "mean_y", "cov_xx", "cov_xy", "cov_yy", "yaw_mu", "kappa");
  for (size_t i = 0; i < cm.components.size(); ++i) {
    const auto& c = cm.components[i];
    fmt::print(
        "{:>5} {:>4} {:>7.4f} {:>9.4f} {:>9.4f} {:>10.3e} {:>10.3e} {:>10.3e} {:>7.3f} {:>8.2f}\n",
        c.index, cm.seat_of[i] < 0 ? std::string("table") : std::to_string(cm.seat_of[i]), c.weight,
        c.mean.x(), c.mean.y(), c.cov(0, 0), c.cov(0, 1), c.cov(1, 1), c.yaw_mu, c.yaw_kappa);
  }
}

std::string json_arrangement(const learner::ArrangementCostmap& cm, const learner::Key& key,
                             const learner::Grid* grid) {
  learner::Costmap t;
  t.type = cm.type;
  t.key = key;
  t.components = cm.components;
  std::string g = cli::json_costmap(t, grid);  // for its components and grid
  const auto at = g.find("\"components\":");
  std::string out = fmt::format(R"({{"type":{},"key":{},"model":"arrangement","rule":"{}",)",
                                cli::json_string(cm.type), cli::json_key(key), cm.rule);
  out += "\"footprint\":" + cli::json_footprint(cm.footprint) + ",\"keepout\":[";
  for (size_t i = 0; i < cm.keepout.size(); ++i) {
    const auto& k = cm.keepout[i];
    out +=
        fmt::format(R"({}{{"type":{},"x":{},"y":{},"yaw":{},"footprint":{}}})", i ? "," : "",
                    cli::json_string(k.type), k.x, k.y, k.yaw ? fmt::format("{}", *k.yaw) : "null",
                    cli::json_footprint(k.footprint));
  }
  out += "],\"ignored\":[";
  for (size_t i = 0; i < cm.ignored.size(); ++i)
    out += fmt::format(R"({}{{"type":{},"x":{},"y":{}}})", i ? "," : "",
                       cli::json_string(cm.ignored[i].type), cm.ignored[i].x, cm.ignored[i].y);
  out += "],\"seats\":[";
  for (size_t i = 0; i < cm.seat_of.size(); ++i)
    out += fmt::format("{}{}", i ? "," : "", cm.seat_of[i]);
  out += "],";
  return out + g.substr(at);
}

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
      o->model.add(sub);
      return [o](const cli::Context& ctx) {
        auto placed = cli::parse_placed(o->placed);
        auto store = cli::open_store(ctx.db_path, cli::Access::Read);
        learner::CostmapEngine engine(store);
        if (o->model.model != "thesis" && !o->key.storage) {
          const learner::Key key = engine.resolve_key(o->key.filter());
          learner::ArrangementEngine ae(store);
          const learner::Arrangement* arr = ae.arrangement(key);
          if (o->model.model == "arrangement" || (arr && !ae.resolve(*arr, o->type).empty())) {
            auto am = ae.query(key, o->type, cli::parse_placed_poses(o->placed));
            learner::Costmap tmp;
            tmp.type = am.type;
            tmp.key = key;
            tmp.components = am.components;
            tmp.surface_box = ae.surface_box(key);
            const bool need_grid = o->json || !o->png.empty() || !o->svg.empty();
            learner::Grid grid;
            if (need_grid && !am.components.empty()) {
              grid = learner::make_grid(tmp, o->resolution, learner::kArrangementNegligible);
              learner::mask_grid(grid, am.components, am.footprint, am.keepout);
            }
            learner::RenderOptions ro;
            ro.samples = o->samples;
            ro.seed = o->seed;
            if (!o->png.empty()) learner::render_png(tmp, grid, o->png, ro);
            if (!o->svg.empty()) learner::render_svg(tmp, grid, o->svg, ro);
            if (o->json)
              fmt::print("{}\n", json_arrangement(am, key, need_grid ? &grid : nullptr));
            else
              print_arrangement(am, key);
            return 0;
          }
        }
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
