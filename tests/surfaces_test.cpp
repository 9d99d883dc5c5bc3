// db/surfaces: the one owner of the surfaces table and its one name rule.
#include "db/surfaces.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "base/error.h"

using namespace placekb;
using namespace placekb::db;

TEST_CASE("a lookup tries the name, then the class, then the name cut at its last '_'") {
  auto s = Store::open(":memory:");
  set_surface(s, "K", "IslandArea", 1, 2, 0.8, 0, 0.8, 2.4, 0.05);
  set_surface(s, "K", "Table_7", 5, 5, 0.8, 0, 1, 1, 0.05);
  set_surface(s, "K", "RoundTable", 9, 9, 0.8, 0, 1, 1, 0.05);
  CHECK(find_surface(s, "K", "IslandArea")->name == "IslandArea");
  CHECK(find_surface(s, "K", "IslandArea_a1B2")->name == "IslandArea");
  CHECK(find_surface(s, "K", "Table_7", "RoundTable")->name == "Table_7");
  CHECK(find_surface(s, "K", "Table_1", "RoundTable")->name == "RoundTable");
  CHECK(find_surface(s, "K", "IslandArea_x", "Unknown")->name == "IslandArea");
  CHECK_FALSE(find_surface(s, "K", "Table_1", "Desk"));  // no Table row
  CHECK_FALSE(find_surface(s, "K", "_IslandArea"));      // a leading '_' cuts nothing
  CHECK_FALSE(find_surface(s, "OTHER", "IslandArea"));   // rows belong to their kitchen
}

TEST_CASE("pose, extent, replacement and the listing") {
  auto s = Store::open(":memory:");
  set_surface(s, "K", "T", 1, 2, 0.8, std::numbers::pi / 2, 2, 1, 0.1);
  auto p = surface_pose(s, "K", "T");
  REQUIRE(p);
  CHECK(p->x == 1);
  CHECK(p->yaw == Approx(std::numbers::pi / 2));
  auto b = surface_extent(s, "K", "T");  // turned by 90 degrees: 1 wide in x, 2 in y
  REQUIRE(b);
  CHECK(b->xmax - b->xmin == Approx(1));
  CHECK(b->ymax - b->ymin == Approx(2));
  put_surface(s, {"K", "T", 3, 4, 0, 0, 0, 0, 1, 1, 1, 0});  // replaces the row
  CHECK(surface_pose(s, "K", "T")->x == 3);
  put_surface(s, {"A", "Z", 0, 0, 0, 0, 0, 0, 1, 1, 1, 0});
  auto all = list_surfaces(s);
  REQUIRE(all.size() == 2);
  CHECK(all[0].kitchen == "A");
  CHECK(all[1].name == "T");
  CHECK_THROWS_AS(set_surface(s, "K", "", 0, 0, 0, 0, 1, 1, 0), Error);
  CHECK_THROWS_AS(set_surface(s, "K", "T", 0, 0, 0, 0, 1, -1, 0), Error);
}
