// The thesis placement CSV (SPEC §1.4), both ways.
//
// Header: kitchen_name,human_name,context,object-type,from-location,from-x,from-y,
// from-orient,to-location,to-x,to-y,to-orient,arm,table_name. `NIL` or an empty field is
// a missing value. Fields may be quoted (RFC 4180: "" inside quotes is a quote).
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "db/store.h"
#include "reasoner/placements.h"

namespace placekb::reasoner {

inline constexpr std::string_view kCsvHeader =
    "kitchen_name,human_name,context,object-type,from-location,from-x,from-y,from-orient,"
    "to-location,to-x,to-y,to-orient,arm,table_name";

// Imports every row of the file into placements (episode_id NULL, source = the file's
// base name, source_row = its line number), replacing the rows an earlier import of a
// file with that base name left. All or nothing: a bad row throws Error(InvalidInput)
// "FILE:LINE: column NAME: expected a number" (or similar) and nothing is imported.
// complete = both locations and all six numbers present. Where the `surfaces` table
// holds (kitchen_name, location) at import time, the pose is also stored in that
// surface's frame (as extraction does). Returns the rows imported.
size_t import_csv(const db::Store& store, const std::string& path);

// Writes the header and the rows list_placements(filter) returns: numbers rounded to 5
// decimals without trailing zeros (as in the thesis file), NIL for missing values.
void export_csv(const db::Store& store, std::ostream& out, const PlacementFilter& filter = {});

// One CSV record split into fields (exposed for tests and other readers). Reads records
// from text, which may span lines inside quotes; line numbers are 1-based.
struct CsvRecord {
  std::vector<std::string> fields;
  size_t line = 0;  // the line the record starts on
};
// Throws Error(InvalidInput) "NAME:LINE: unterminated quote" for a broken quote.
std::vector<CsvRecord> parse_csv(std::string_view text, std::string_view name);

// The thesis number format: fixed 5 decimals, trailing zeros and a bare "." removed,
// "-0" written as "0".
std::string format_number(double v);

}  // namespace placekb::reasoner
