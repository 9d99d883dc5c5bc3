// Pictures of a costmap with cairo (PNG and SVG), as the thesis showed them as figures:
// the grid as a heat map, the 1/2/3-sigma ellipses of each component, yaw arrows of a
// few seeded samples, the surface's outline where known, the placed objects, a legend.
// The map frame is drawn with x to the right and y up.
#pragma once

#include <cstdint>
#include <string>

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

}  // namespace placekb::learner
