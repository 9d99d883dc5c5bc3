// The generator's fixed world: the thesis kitchen's island table, storage surfaces and
// seats, and the family proportions. Positions are read off thesis_placements.csv:
// storage boxes span the from-x/from-y ranges seen per from-location, seats sit at the
// four k-means clusters of BowlLarge to-x/to-y (see docs/generator.md for the numbers).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "base/error.h"
#include "generator/generator.h"

namespace placekb::generator {

const Surface& island_table() {
  // Spans x in [-1.32, -0.515], y in [0.565, 3.02]; top face at z = 0.875.
  static const Surface s{"IslandArea", "IslandArea", -0.9175, 1.7925, 0.85,
                         0.0,          0.805,        2.455,   0.05};
  return s;
}

const std::vector<Surface>& storage_surfaces() {
  // Heights (z) are not in the CSV; they are plausible drawer/shelf heights.
  static const std::vector<Surface> s = {
      {"SinkDrawerLeftTop_05qp", "SinkDrawerLeftTop", 1.17, 1.01, 0.74, 0.0, 0.60, 0.46, 0.02},
      {"SinkDrawerLeftMiddle_jqU4", "SinkDrawerLeftMiddle", 1.055, 0.94, 0.50, 0.0, 0.36, 0.54,
       0.02},
      {"IslandDrawerBottomLeft_nhwy", "IslandDrawerBottomLeft", -0.76, 1.295, 0.15, 0.0, 0.44, 1.27,
       0.02},
      {"IslandDrawerBottomMiddle_H0F7", "IslandDrawerBottomMiddle", -0.935, 1.36, 0.36, 0.0, 0.61,
       0.94, 0.02},
      {"OvenDrawerRight_pd6Y", "OvenDrawerRight", 1.28, 1.43, 0.22, 0.0, 0.45, 0.50, 0.02},
      {"FridgeDoorBottomShelf_94Zy", "FridgeDoorBottomShelf", 1.175, -1.20, 0.45, 0.0, 0.16, 0.30,
       0.02},
      {"FridgeGlassShelf_BgAr", "FridgeGlassShelf", 1.66, -0.94, 0.95, 0.0, 0.45, 0.45, 0.02},
  };
  return s;
}

const std::vector<Seat>& seats() {
  constexpr double pi = std::numbers::pi;
  static const std::vector<Seat> s = {
      {"right_bottom", -0.670, 1.055, pi, "x_max"},    // right_side_table_muesli's seat
      {"right_top", -0.681, 1.772, pi, "x_max"},       // rob-muesli's seat
      {"bottom_end", -0.910, 0.684, pi / 2, "y_min"},  // human-muesli's seat
      {"left_bottom", -1.148, 0.994, 0.0, "x_min"},    // only in full_breakfast_setup
  };
  return s;
}

std::vector<Seat> layout_seats(int n) {
  constexpr double pi = std::numbers::pi;
  if (n < 1 || n > 6) throw Error(Error::Kind::Usage, "--table-seats must be 1..6");
  std::vector<Seat> s = seats();
  s.push_back({"left_top", -1.148, 1.772, 0.0, "x_min"});
  s.push_back({"top_end", -0.910, 2.900, -pi / 2, "y_max"});
  s.resize(static_cast<size_t>(n));
  return s;
}

const char* family_name(Family f) {
  switch (f) {
    case Family::HumanMuesli:
      return "human-muesli";
    case Family::RobMuesli:
      return "rob-muesli";
    case Family::RightSideTableMuesli:
      return "right_side_table_muesli";
    case Family::FullBreakfastSetup:
      return "full_breakfast_setup";
  }
  return "?";
}

std::array<int, 4> family_counts(int n) {
  if (n < 1) throw Error(Error::Kind::Usage, "--episodes must be at least 1");
  constexpr std::array<int64_t, 4> w = {5, 11, 9, 11};  // the thesis's Table 1
  constexpr int64_t total = 36;
  std::array<int, 4> c{};
  std::array<int64_t, 4> frac{};
  int64_t assigned = 0;
  for (size_t i = 0; i < 4; ++i) {
    c[i] = static_cast<int>(n * w[i] / total);
    frac[i] = n * w[i] % total;
    assigned += c[i];
  }
  std::array<size_t, 4> order = {0, 1, 2, 3};
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return frac[a] > frac[b]; });
  for (size_t k = 0; assigned < n; ++k, ++assigned) ++c[order[k]];
  return c;
}

}  // namespace placekb::generator
