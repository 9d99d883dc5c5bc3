// placekb::reasoner — placements: one row per grasp, extracted from an episode (SPEC §3)
// or imported from a thesis CSV (SPEC §1.4, see reasoner/csv.h).
//
// Extraction, for each GraspingSomething event G on object O (objectActedOn) by hand H
// (performedBy) in an episode:
// - storage = the partner that supports (SupportedBySituation: isSupported=O,
//   isSupporting=S) or touches (TouchingSituation: inContact {O, S}) O at G.start;
//   destination = the same at the rest time r, where also a contact that begins in
//   (r, r + kRestSlack] counts. Intervals are closed; a NULL end time is open-ended.
// - Ranking of candidate partners (first difference wins): SupportedBy before Touching;
//   kind 'surface' before other kinds; the latest-starting contact; the smaller name.
//   Hands and cameras (kind hand/camera) and O itself are never locations.
// - Rest time r: the end of the *matching* PlacingSomething, i.e. a PlacingSomething
//   on O whose end lies in [G.start, G.end + kPlacingSlack]; among several the one
//   whose end is nearest G.end (then the earlier start, then the name). Without one,
//   r = G.end.
// - Poses: O's latest pose sample at or before G.start, resp. r (db::PoseReader::at).
// - arm: "LEFT"/"RIGHT" from H's class name prefix (LeftHand.../RightHand...), else "".
// - yaw = atan2(2(wz + xy), 1 - 2(y^2 + z^2)) in (-pi, pi] (see base/geometry.h).
// - A placement with a missing surface or pose is kept with complete = false.
// - Where the surface's pose is known (the surface entity's x..qw, else the `surfaces`
//   row (kitchen, entity name), else (kitchen, entity class)), the pose is also stored
//   in the surface's planar frame (from_surface / to_surface).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/geometry.h"
#include "db/store.h"
#include "reasoner/aliases.h"

namespace placekb::reasoner {

inline constexpr double kRestSlack = 1.0;     // s: a contact beginning this soon after rest counts
inline constexpr double kPlacingSlack = 1.0;  // s: a PlacingSomething may end this long after G.end

struct Placement {  // one row of the placements table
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

// CSV rows first (by source, source_row), then extracted rows (by episode, from_time, pk).
std::vector<Placement> list_placements(const db::Store& store, const PlacementFilter& filter = {});

// Extracts the placements of one episode, replacing that episode's rows, in one
// transaction (a savepoint when the caller already holds one). Returns how many rows.
// Throws Error(NotFound) for an unknown episode id.
size_t extract_placements(const db::Store& store, int64_t episode_id);

// Extracts for every episode that has no placement rows yet (call after ingest).
// Returns how many episodes were processed.
size_t refresh_placements(const db::Store& store);

namespace detail {
// The filtered, ordered placements query that list_placements and export_csv share.
// `select` is the column list over `placements p LEFT JOIN episodes ep`; nullopt when
// the filter's type resolves to nothing (no rows).
std::optional<db::Statement> query_placements(const db::Store& store, const PlacementFilter& f,
                                              std::string_view select);
}  // namespace detail

}  // namespace placekb::reasoner
