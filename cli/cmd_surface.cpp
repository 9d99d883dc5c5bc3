// `placekb surface set KITCHEN NAME --x X --y Y --sx SX --sy SY [--z Z] [--sz SZ] [--yaw A]`
// defines a surface's geometry (the `surfaces` table), e.g. the thesis table, which a
// CSV import does not carry:
//   placekb surface set KITCHEN IslandArea --x -0.9175 --y 1.7925 --sx 0.805 --sy 2.455
// Costmap grids are clipped to it; an existing row of that name is replaced, and `set` says
// so. `placekb surface list [--json]` prints the stored surfaces.
#include <fmt/format.h>

#include <memory>
#include <optional>
#include <vector>

#include "cli/command.h"
#include "cli/json.h"
#include "cli/validators.h"
#include "db/store.h"
#include "db/surfaces.h"

namespace {

using namespace placekb;

struct Options {
  std::string kitchen, name;
  double x = 0, y = 0, z = 0, sx = 0, sy = 0, sz = 0.05, yaw = 0;
  bool json = false;
};

std::string describe(const db::Surface& s) {
  return fmt::format("centre ({}, {}, {}) yaw {:.4f} size {} x {} x {}", s.x, s.y, s.z,
                     s.pose().yaw, s.sx, s.sy, s.sz);
}

void print_json(const std::vector<db::Surface>& all) {
  fmt::print("[");
  for (size_t i = 0; i < all.size(); ++i) {
    const auto& s = all[i];
    const Box b = s.extent();
    fmt::print(
        "{}\n{{\"kitchen\":{},\"name\":{},\"x\":{},\"y\":{},\"z\":{},\"yaw\":{},"
        "\"quaternion\":[{},{},{},{}],\"size\":[{},{},{}],"
        "\"extent\":{{\"xmin\":{},\"xmax\":{},\"ymin\":{},\"ymax\":{}}}}}",
        i ? "," : "", cli::json_string(s.kitchen), cli::json_string(s.name), s.x, s.y, s.z,
        s.pose().yaw, s.qx, s.qy, s.qz, s.qw, s.sx, s.sy, s.sz, b.xmin, b.xmax, b.ymin, b.ymax);
  }
  fmt::print("{}]\n", all.empty() ? "" : "\n");
}

const cli::Registrar reg{
    "surface", "Define or list surface geometry (used to clip costmaps)", [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.require_subcommand(1);
      auto* set = sub.add_subcommand("set", "Set a surface's centre, size and yaw (map frame)");
      set->add_option("KITCHEN", o->kitchen, "Kitchen")->required();
      set->add_option("NAME", o->name, "Surface name as in placements' to-location")->required();
      set->add_option("--x", o->x, "Centre x (m)")->required()->check(cli::finite_number());
      set->add_option("--y", o->y, "Centre y (m)")->required()->check(cli::finite_number());
      set->add_option("--z", o->z, "Centre z (m)")->check(cli::finite_number());
      set->add_option("--sx", o->sx, "Size along the surface's x (m)")
          ->required()
          ->check(cli::positive_number());
      set->add_option("--sy", o->sy, "Size along the surface's y (m)")
          ->required()
          ->check(cli::positive_number());
      set->add_option("--sz", o->sz, "Thickness (m)")->check(cli::finite_number(false, true));
      set->add_option("--yaw", o->yaw, "Rotation about z (rad)")->check(cli::finite_number());
      auto* list = sub.add_subcommand("list", "Print the stored surfaces");
      list->add_flag("--json", o->json, "Machine-readable output");
      for (auto* c : {set, list}) c->fallthrough();  // `surface list --db F`
      return [o, set, list](const cli::Context& ctx) {
        auto store =
            cli::open_store(ctx.db_path, set->parsed() ? cli::Access::Create : cli::Access::Read);
        if (set->parsed()) {
          std::optional<db::Surface> before;
          for (const auto& s : db::list_surfaces(store))
            if (s.kitchen == o->kitchen && s.name == o->name) before = s;
          db::set_surface(store, o->kitchen, o->name, o->x, o->y, o->z, o->yaw, o->sx, o->sy,
                          o->sz);
          auto b = db::surface_extent(store, o->kitchen, o->name);
          fmt::print("{} {}: x in [{:.4f}, {:.4f}], y in [{:.4f}, {:.4f}]\n", o->kitchen, o->name,
                     b->xmin, b->xmax, b->ymin, b->ymax);
          if (before)
            fmt::print("replaced the earlier {} {}: {}\n", o->kitchen, o->name, describe(*before));
          return 0;
        }
        (void)list;
        const auto all = db::list_surfaces(store);
        if (o->json) {
          print_json(all);
          return 0;
        }
        for (const auto& s : all) fmt::print("{} {} {}\n", s.kitchen, s.name, describe(s));
        return 0;
      };
    }};

}  // namespace
