// Footprints: an object's outline on the table, per VR type, and whether two placed
// outlines overlap. The table-setting simulation of learner/evaluate.h counts overlaps
// with them; `evaluate --footprints FILE` reads a table of its own.
#pragma once

#include <map>
#include <string>

#include "learner/sampling.h"

namespace placekb::learner {

// An object's outline on the table: a circle of diameter `length`, or a box `length`
// along the object's yaw direction and `width` across it, centred on its position.
struct Footprint {
  enum class Shape { Circle, Box };
  Shape shape = Shape::Circle;
  double length = 0.10, width = 0.10;  // m
};
using FootprintTable = std::map<std::string, Footprint>;  // by VR type

// The built-in table (documented in docs/evaluate.md), for the thesis's VR types.
FootprintTable default_footprints();
// Reads `type,shape,length,width` rows (a header line first; shape circle|box; width is
// ignored for circles) and returns `base` with those rows replacing or adding entries.
// Error(InvalidInput) naming the file and line for a malformed row.
FootprintTable read_footprints(const std::string& path, FootprintTable base);
// The type's footprint, else the table's "*" entry, else a 10 cm circle.
Footprint footprint_of(const FootprintTable& t, const std::string& type);
// Whether two placed footprints overlap with positive area (touching is no overlap).
bool footprints_overlap(const Footprint& a, const Pose& pa, const Footprint& b, const Pose& pb);

}  // namespace placekb::learner
