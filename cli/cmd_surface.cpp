// `placekb surface set KITCHEN NAME --x X --y Y --sx SX --sy SY [--z Z] [--sz SZ] [--yaw A]`
// defines a surface's geometry (the `surfaces` table), e.g. the thesis table, which a
// CSV import does not carry:
//   placekb surface set KITCHEN IslandArea --x -0.9175 --y 1.7925 --sx 0.805 --sy 2.455
// Costmap grids are clipped to it. `placekb surface list` prints the stored surfaces.
#include <fmt/format.h>

#include <memory>

#include "cli/command.h"
#include "db/store.h"
#include "db/surfaces.h"

namespace {

using namespace placekb;

struct Options {
  std::string kitchen, name;
  double x = 0, y = 0, z = 0, sx = 0, sy = 0, sz = 0.05, yaw = 0;
};

const cli::Registrar reg{
    "surface", "Define or list surface geometry (used to clip costmaps)", [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.require_subcommand(1);
      auto* set = sub.add_subcommand("set", "Set a surface's centre, size and yaw (map frame)");
      set->add_option("KITCHEN", o->kitchen, "Kitchen")->required();
      set->add_option("NAME", o->name, "Surface name as in placements' to-location")->required();
      set->add_option("--x", o->x, "Centre x (m)")->required();
      set->add_option("--y", o->y, "Centre y (m)")->required();
      set->add_option("--z", o->z, "Centre z (m)");
      set->add_option("--sx", o->sx, "Size along the surface's x (m)")->required();
      set->add_option("--sy", o->sy, "Size along the surface's y (m)")->required();
      set->add_option("--sz", o->sz, "Thickness (m)");
      set->add_option("--yaw", o->yaw, "Rotation about z (rad)");
      auto* list = sub.add_subcommand("list", "Print the stored surfaces");
      for (auto* c : {set, list}) c->fallthrough();  // `surface list --db F`, as alias does
      return [o, set, list](const cli::Context& ctx) {
        auto store =
            cli::open_store(ctx.db_path, set->parsed() ? cli::Access::Create : cli::Access::Read);
        if (set->parsed()) {
          db::set_surface(store, o->kitchen, o->name, o->x, o->y, o->z, o->yaw, o->sx, o->sy,
                          o->sz);
          auto b = db::surface_extent(store, o->kitchen, o->name);
          fmt::print("{} {}: x in [{:.4f}, {:.4f}], y in [{:.4f}, {:.4f}]\n", o->kitchen, o->name,
                     b->xmin, b->xmax, b->ymin, b->ymax);
          return 0;
        }
        (void)list;
        for (const auto& s : db::list_surfaces(store)) {
          fmt::print("{} {} centre ({}, {}, {}) yaw {:.4f} size {} x {} x {}\n", s.kitchen, s.name,
                     s.x, s.y, s.z, s.pose().yaw, s.sx, s.sy, s.sz);
        }
        return 0;
      };
    }};

}  // namespace
