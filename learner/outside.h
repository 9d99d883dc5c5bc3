// Placements that cannot be right (SPEC §11): a placement end (where the object was taken
// from, or put) lying outside its location's stored surface extent by more than half its
// footprint's longest side. A unit slip (millimetres in a metres column) puts a row
// hundreds of metres off the table; learning from it spreads a component over the whole
// table and adds seats far away. `import-csv` refuses a file holding such rows and `learn`
// leaves stored ones out (unless told to include them), naming them in both cases.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "db/placements.h"
#include "db/store.h"
#include "db/surfaces.h"
#include "learner/footprint.h"

namespace placekb::learner {

struct OutsidePlacement {
  int64_t pk = 0;                     // 0 for rows not yet stored
  std::string source;                 // "episode" or the CSV import's name / file
  std::optional<int64_t> source_row;  // CSV line number
  std::string episode;                // "" for CSV rows
  std::string type;
  bool destination = true;  // which end: the destination (to), else the storage (from)
  std::string location;     // the end's location, as stored
  std::string surface;      // the surfaces row it was checked against
  double x = 0, y = 0;      // map frame
  double beyond = 0;        // metres outside the extent, past the allowed margin
};

struct OutsideCheck {
  size_t surfaces = 0;  // stored surfaces: 0 means nothing could be checked
  std::vector<OutsidePlacement> rows;
  std::set<int64_t> pks() const;
};

// How far (m) the point lies outside surface s's extent beyond half the footprint's
// longest side, or nullopt when it is within that margin.
std::optional<double> outside_by(const db::Surface& s, const Footprint& f, double x, double y);

// The given rows (not yet stored: a CSV about to be imported) checked against the store's
// surfaces and footprints.
OutsideCheck check_outside(const db::Store& store, const std::vector<db::PlacementRow>& rows);
// Every stored complete placement checked.
OutsideCheck check_outside(const db::Store& store);

// "file line 12: SpoonSoup destination at (701.25, 1.2) is 699.9 m outside IslandArea";
// at most `limit` rows, then how many more.
std::string describe_outside(const std::vector<OutsidePlacement>& rows, size_t limit = 10);

// import-csv's check: Error(InvalidInput) naming file and rows when any row is outside.
void refuse_outside(const db::Store& store, const std::vector<db::PlacementRow>& rows,
                    const std::string& file);

}  // namespace placekb::learner
