// Pictures of a costmap with cairo (PNG and SVG), as the thesis showed them as figures:
// the grid as a heat map, the 1/2/3-sigma ellipses of each component, yaw arrows of a
// few seeded samples, the surface's outline where known, the placed objects, a legend.
// The map frame is drawn with x to the right and y up.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "learner/costmap.h"
#include "learner/grid.h"

namespace placekb::learner {

struct RenderOptions {
  double pixels_per_metre = 320;  // of the map frame
  int samples = 16;               // yaw arrows
  uint64_t seed = 0;              // for those samples
  std::string title;              // default: type, role and key
};

// Writes the picture. Error(InvalidInput) when the file cannot be written.
void render_png(const Costmap& cm, const Grid& grid, const std::string& path,
                const RenderOptions& opts = {});
void render_svg(const Costmap& cm, const Grid& grid, const std::string& path,
                const RenderOptions& opts = {});

// A learned seat layout (SPEC §8, `placekb seats --png/--svg`): the table, each seat as a
// dot with an arrow along its facing (from the person into the table) and its index, and
// each type's seat-relative model placed at every seat (1/2/3-sigma ellipses in the map
// frame, one colour per type).
struct SeatPicture {
  struct SeatMark {
    double x = 0, y = 0, facing = 0, weight = 0;
  };
  struct TypeMark {
    std::string type;
    std::vector<Component> components;  // map frame
  };
  std::string title, subtitle;
  std::optional<Box> table;
  std::vector<SeatMark> seats;
  std::vector<TypeMark> types;
  double pixels_per_metre = 320;
};

void render_seats_png(const SeatPicture& pic, const std::string& path);
void render_seats_svg(const SeatPicture& pic, const std::string& path);

}  // namespace placekb::learner
