// The thesis placement CSV (SPEC §1.4), both ways: import into and export from the
// placements table (db/placements.h).
//
// Header: kitchen_name,human_name,context,object-type,from-location,from-x,from-y,
// from-orient,to-location,to-x,to-y,to-orient,arm,table_name. `NIL` or an empty field is
// a missing value. Fields may be quoted (RFC 4180, base/csv.h).
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>

#include "db/placements.h"
#include "db/store.h"

namespace placekb::reasoner {

inline constexpr std::string_view kCsvHeader =
    "kitchen_name,human_name,context,object-type,from-location,from-x,from-y,from-orient,"
    "to-location,to-x,to-y,to-orient,arm,table_name";

// Imports every row of the file into placements (episode_id NULL, source = the file's
// base name, source_row = its line number), replacing the rows an earlier import of a
// file with that base name left. All or nothing: a bad row throws Error(InvalidInput)
// "FILE:LINE: column NAME: expected a number" (or similar) and nothing is imported.
// complete = both locations and all six numbers present. Where the `surfaces` table
// holds the location under kitchen_name at import time (looked up by name as
// db/surfaces.h says), the pose is also stored in that surface's frame (as extraction
// does). Returns the rows imported.
size_t import_csv(const db::Store& store, const std::string& path);

// Writes the header and the rows list_placements(filter) returns: numbers rounded to 5
// decimals without trailing zeros (as in the thesis file), NIL for missing values.
void export_csv(const db::Store& store, std::ostream& out, const db::PlacementFilter& filter = {});

// The thesis number format: fixed 5 decimals, trailing zeros and a bare "." removed,
// "-0" written as "0".
std::string format_number(double v);

}  // namespace placekb::reasoner
