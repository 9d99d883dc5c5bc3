// Footprints: an object's outline on the table, per VR type, and whether two placed
// outlines overlap (SPEC §8). The store keeps them in the `footprints` table (this module
// is its only reader and writer; schema v3 seeds the built-in rows); the arrangement
// model's keep-out and the table-setting simulation of learner/evaluate.h use them;
// `evaluate --footprints FILE` overrides them for one run.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "db/store.h"
#include "learner/sampling.h"

namespace placekb::learner {

// An object's outline on the table: a circle of diameter `length`, or a box `length`
// along the object's yaw direction and `width` across it, centred on its position.
struct Footprint {
  enum class Shape { Circle, Box };
  Shape shape = Shape::Circle;
  double length = 0.10, width = 0.10;  // m
  bool operator==(const Footprint&) const = default;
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
// Exact for circles and oriented boxes (separating axes; circle-box by the nearest point).
bool footprints_overlap(const Footprint& a, const Pose& pa, const Footprint& b, const Pose& pb);
// The footprint to test when the yaw is unknown: a box counts as its circumscribed circle.
Footprint without_yaw(const Footprint& f);
const char* shape_name(Footprint::Shape s);  // "circle" / "box"

// ---- the store's table ---------------------------------------------------------------
struct FootprintRow {
  std::string type;
  Footprint footprint;
  bool builtin = false;
};
// Every row, by type ("*" is the fallback).
std::vector<FootprintRow> list_footprints(const db::Store& store);
// The rows as a table (for footprint_of).
FootprintTable load_footprints(const db::Store& store);
// Writes TYPE's footprint, replacing its row. Error(InvalidArgument) for an empty type or
// a non-positive or non-finite size.
void set_footprint(const db::Store& store, const std::string& type, const Footprint& f);
// Reads FILE as read_footprints does and writes every row, in one transaction. Returns the
// number of rows written.
size_t import_footprints(const db::Store& store, const std::string& path);

}  // namespace placekb::learner
