// The `placements` table: one row per grasp extracted from an episode (the algorithm is
// reasoner/placements.h, SPEC §3) or per imported row of a thesis CSV (reasoner/csv.h,
// SPEC §1.4). This module is the table's owner: extraction and import decide what goes
// in, learning and the queries read it back through here (db/aliases.h's resolve_type
// probes its type column too).
//
// Rows: map-frame poses (x, y, yaw), the same in the surface's frame where its pose is
// known (sx, sy, syaw), locations, times; a missing value is NULL. `complete` is 1 when
// both locations and both map-frame poses are known. Extracted rows belong to their
// episode (deleted with it); CSV rows have no episode and are keyed by their source (the
// import's name: the file's base name, with a suffix when another import holds it; see
// reasoner/csv.h) and source_row (its line).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/geometry.h"
#include "db/store.h"

namespace placekb::db {

// One row as it is stored, NULL as nullopt. A CSV row may hold part of a pose (from-x
// without from-y), so the coordinates are optional one by one.
struct PlacementRow {
  int64_t pk = 0;                     // set when read; ignored by insert_placement
  std::string episode;                // set when read: the episode's name, "" for CSV rows
  std::optional<int64_t> episode_id;  // nullopt for CSV rows
  std::string source;                 // "episode" or the imported CSV's base name
  std::optional<int64_t> source_row;  // CSV line number
  std::string kitchen, human, context, table, type;
  std::optional<std::string> object, grasp_event, arm;  // arm "LEFT" / "RIGHT"
  struct End {  // where the move starts (from: storage) or ends (to: destination)
    std::optional<std::string> location;
    std::optional<double> x, y, yaw;     // map frame
    std::optional<double> sx, sy, syaw;  // the location's surface frame
    std::optional<double> time;
  };
  End from, to;
  bool complete = false;
};

// A row as queries use it: whole poses, "" for a missing object, event or arm.
struct Placement {
  int64_t pk = 0;
  std::optional<int64_t> episode_id;  // nullopt for CSV rows
  std::string episode;                // episode name, or "" for CSV rows
  std::string source;                 // "episode" or the imported CSV's base name
  std::optional<int64_t> source_row;  // CSV line number
  std::string kitchen, human, context, table;
  std::string object, type, grasp_event, arm;  // "" when unknown; arm "LEFT"/"RIGHT"/""
  std::optional<std::string> from_location, to_location;
  std::optional<Pose2D> from, to;                  // map frame
  std::optional<Pose2D> from_surface, to_surface;  // surface frame, where the surface pose is known
  std::optional<double> from_time, to_time;
  bool complete = false;
};

// Every set field must match. `type` goes through resolve_type (an alias such as
// "spoon" selects all its VR types); a type that resolves to nothing matches nothing.
struct PlacementFilter {
  std::optional<std::string> episode{}, type{}, kitchen{}, human{}, context{}, table{};
  bool complete_only = false;
};

// The rows the filter selects, CSV rows first (by source, source_row), then extracted
// rows (by episode, from_time, pk): the order of list_placements and of the CSV export.
void for_each_placement(const Store& store, const PlacementFilter& filter,
                        const std::function<void(const PlacementRow&)>& f);
std::vector<Placement> list_placements(const Store& store, const PlacementFilter& filter = {});

// One complete row as learning reads it; the views are valid during the callback.
struct CompletePlacement {
  int64_t pk = 0;
  std::string_view kitchen, human, context, table, type;
  std::optional<std::string_view> from_location, to_location;
  std::optional<Pose2D> from, to;                  // map frame
  std::optional<Pose2D> from_surface, to_surface;  // surface frame
};
// Every complete row, ordered by (kitchen, human, context, table, type) byte-wise (the
// placements_by_key index, so SQLite does not sort). Reads only these columns: a
// PlacementRow with its dozen strings per row was a third of `learn` on the thesis CSV.
void for_each_complete_placement(const Store& store,
                                 const std::function<void(const CompletePlacement&)>& f);

// Writing. REQUIRES: the caller holds a transaction when several writes must land
// together.
void insert_placement(const Store& store, const PlacementRow& row);
// Both return the rows deleted.
int64_t delete_episode_placements(const Store& store, int64_t episode_id);
// The CSV rows of one import (source = its name).
int64_t delete_imported_placements(const Store& store, std::string_view source);

// CSV imports: the rows without an episode, grouped by source (the import's name).
struct ImportSummary {
  std::string name;
  int64_t rows = 0;
};
std::vector<ImportSummary> list_imports(const Store& store);  // by name
// The rows of one import, by source_row (empty when there is no such import).
std::vector<PlacementRow> imported_rows(const Store& store, std::string_view name);

// What learning can use and why the rest is left out (the `learn` summary).
struct PlacementCounts {
  int64_t total = 0, complete = 0;
  int64_t no_surface = 0;  // incomplete: the storage or destination surface is unknown
  int64_t no_pose = 0;     // incomplete: part of the storage or destination pose is unknown
};
PlacementCounts count_placements(const Store& store);

// Episodes without any placement row, by id: those that extraction has not seen (or
// that have no grasps).
std::vector<int64_t> episodes_without_placements(const Store& store);
// How many rows came from CSV imports.
int64_t count_imported_placements(const Store& store);

}  // namespace placekb::db
