// Pictures of a placement answer with cairo (PNG and SVG), as the thesis showed them as
// figures: the grid as a heat map, the 1/2/3-sigma ellipses of each component, yaw arrows
// of a few seeded samples (drawn as the answer samples: the arrangement's avoid the
// keep-out), the surface's outline where known, the placed objects with their footprints
// (the arrangement's keep-out), and a legend with the title, the rule and the surface.
// Components whose weight is negligible (below kNegligibleShare of the heaviest) are drawn
// dotted and marked so in the legend. Colours: one per component index, and one per placed
// type, distinct past the ten of the base palette. The map frame is drawn with x to the
// right and y up.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "learner/grid.h"
#include "learner/placement_query.h"

namespace placekb::learner {

struct RenderOptions {
  double pixels_per_metre = 320;  // of the map frame
  int samples = 16;               // yaw arrows
  uint64_t seed = 0;              // for those samples
  std::string title;              // default: type, role and the model that answered
};

// A component this far below the heaviest one's weight adds nothing a planner would see.
inline constexpr double kNegligibleShare = 0.01;

// Writes the picture, marked as placekb's (base/output_file.h: a PNG tEXt chunk
// "Software" = "placekb", an SVG comment), so that a command may later overwrite it.
// Whether path may be overwritten is the caller's check (output::check_pictures).
// Error(InvalidInput) when the file cannot be written.
void render_png(const PlacementAnswer& a, const Grid& grid, const std::string& path,
                const RenderOptions& opts = {});
void render_svg(const PlacementAnswer& a, const Grid& grid, const std::string& path,
                const RenderOptions& opts = {});

// The words of a costmap picture as draw writes them: the legend's title, the model that
// answered, the key line, the rule line ("rule: started   on: IslandArea"), the count of placed
// objects, and each placed object's label on the map (the arrangement's with the seat that explains
// it).
struct PictureText {
  std::string title, model, key, rule, placed_count;
  std::vector<std::string> placed;  // per PlacementAnswer::placed
};
PictureText picture_text(const PlacementAnswer& a, const RenderOptions& opts = {});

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

// Marked and checked as render_png's.
void render_seats_png(const SeatPicture& pic, const std::string& path);
void render_seats_svg(const SeatPicture& pic, const std::string& path);

}  // namespace placekb::learner
