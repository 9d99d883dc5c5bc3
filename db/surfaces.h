// The `surfaces` table: where a kitchen's surfaces (the table, a counter) stand and how
// large they are. Ingest writes the surface entities whose pose and size an event log
// gives, `placekb surface set` writes any; extraction and CSV import read them for
// surface frames (SPEC §3), costmaps to clip their grids and to place models learned in
// a surface's frame. This module is the table's only reader and writer.
//
// A row is keyed (kitchen, name). Ingest keys a surface by its entity name
// (IslandArea_a1B2), `surface set` by what the user types, usually the class as the
// thesis CSV's locations name it (IslandArea). So every lookup by name follows one rule,
// the first row found wins:
//   1. the name itself;
//   2. the surface's class, where the caller knows it (extraction knows the entity's);
//   3. the name cut at its last '_' (IslandArea_a1B2 -> IslandArea), when the '_' is
//      not its first character.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/geometry.h"
#include "db/store.h"

namespace placekb::db {

struct Surface {
  std::string kitchen, name;
  double x = 0, y = 0, z = 0;             // centre, map frame
  double qx = 0, qy = 0, qz = 0, qw = 1;  // orientation
  double sx = 0, sy = 0, sz = 0;          // size along the surface's own axes
  // The planar pose: centre and yaw about z.
  Pose2D pose() const;
  // The footprint (sx by sy about the centre, turned by the yaw) projected onto the map
  // axes.
  Box extent() const;
};

// Writes the row (kitchen, name), replacing an existing one.
void put_surface(const Store& store, const Surface& s);

// put_surface from a centre (x, y, z), a yaw about z and a size. Error(InvalidArgument)
// for an empty kitchen or name, a non-positive sx or sy, or a negative sz.
void set_surface(const Store& store, const std::string& kitchen, const std::string& name, double x,
                 double y, double z, double yaw, double sx, double sy, double sz);

// The row for name under the rule above; cls is the surface's class when known.
std::optional<Surface> find_surface(const Store& store, std::string_view kitchen,
                                    std::string_view name,
                                    std::optional<std::string_view> cls = std::nullopt);
// find_surface(...)->extent(), or nullopt.
std::optional<Box> surface_extent(const Store& store, std::string_view kitchen,
                                  std::string_view name);
// find_surface(...)->pose(), or nullopt.
std::optional<Pose2D> surface_pose(const Store& store, std::string_view kitchen,
                                   std::string_view name,
                                   std::optional<std::string_view> cls = std::nullopt);

// Every row, ordered by kitchen and name.
std::vector<Surface> list_surfaces(const Store& store);

}  // namespace placekb::db
