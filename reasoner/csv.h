// The thesis placement CSV (SPEC §1.4), both ways: import into and export from the
// placements table (db/placements.h).
//
// Header: kitchen_name,human_name,context,object-type,from-location,from-x,from-y,
// from-orient,to-location,to-x,to-y,to-orient,arm,table_name. `NIL` or an empty field is
// a missing value. Fields may be quoted (RFC 4180, base/csv.h).
#pragma once

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/placements.h"
#include "db/store.h"

namespace placekb::reasoner {

inline constexpr std::string_view kCsvHeader =
    "kitchen_name,human_name,context,object-type,from-location,from-x,from-y,from-orient,"
    "to-location,to-x,to-y,to-orient,arm,table_name";

// Imports every row of the file into placements as one *import* (SPEC §11): episode_id
// NULL, source = the import's name, source_row = the row's line number. Nothing already
// stored is replaced unless asked for:
// - The import's name is the file's base name, or, when another import holds that name,
//   the base name with a suffix before its extension (thesis_placements-2.csv, -3, ...).
//   ("episode", the source of extracted rows, is never an import's name.)
// - A file whose rows equal those of an existing import (same lines, same values; the
//   file name does not matter) imports nothing: Status::Unchanged, name = that import.
// - options.replace = NAME replaces the rows of import NAME by the file's
//   (Status::Replaced; Unchanged when they are equal already); Error(NotFound) listing
//   the imports when there is no import NAME.
// All or nothing: a bad row throws Error(InvalidInput) "FILE:LINE: column NAME: expected a
// number" (or similar) and nothing is imported or replaced. complete = both locations and
// all six numbers present. Where the `surfaces` table holds the location under
// kitchen_name at import time (looked up by name as db/surfaces.h says), the pose is also
// stored in that surface's frame (as extraction does; `learn --frame surface` computes it
// for rows imported before their surface was known).
struct CsvImportOptions {
  std::optional<std::string> replace;  // the name of the import to replace
  // Called with the parsed rows inside the import's transaction, before they are written;
  // throwing refuses the file. The CLI checks the rows against the stored surfaces here
  // (learner::refuse_outside): the reasoner layer knows no footprints.
  std::function<void(const std::vector<db::PlacementRow>&)> check;
};
struct CsvImport {
  enum class Status { Added, Unchanged, Replaced };
  Status status = Status::Added;
  std::string name;           // the import's name ("" when the file holds no rows)
  size_t rows = 0;            // the rows the import holds now
  size_t replaced_rows = 0;   // Replaced: the rows it held before
  std::string name_taken_by;  // Added under a suffixed name: the base name (taken)
};
CsvImport import_csv_file(const db::Store& store, const std::string& path,
                          const CsvImportOptions& options = {});
// import_csv_file(store, path).rows: the rows the file's import holds.
size_t import_csv(const db::Store& store, const std::string& path);

// Writes the header and the rows list_placements(filter) returns: numbers rounded to 5
// decimals without trailing zeros (as in the thesis file), NIL for missing values.
void export_csv(const db::Store& store, std::ostream& out, const db::PlacementFilter& filter = {});

// The thesis number format: fixed 5 decimals, trailing zeros and a bare "." removed,
// "-0" written as "0".
std::string format_number(double v);

}  // namespace placekb::reasoner
