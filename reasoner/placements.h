// placekb::reasoner — placement extraction (SPEC §3): one placements row (db/placements.h)
// per grasp of an episode. Imported rows come from a thesis CSV (reasoner/csv.h).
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
// - yaw: the rotation about z of O's quaternion, in (-pi, pi] (base/geometry.h).
// - A placement with a missing surface or pose is kept with complete = false.
// - Where the surface's pose is known (the surface entity's x..qw, else its `surfaces`
//   row, looked up by entity name and class as db/surfaces.h says), the pose is also
//   stored in the surface's planar frame (from_surface / to_surface).
#pragma once

#include <cstdint>
#include <optional>

#include "db/placements.h"
#include "db/store.h"

namespace placekb::reasoner {

inline constexpr double kRestSlack = 1.0;     // s: a contact beginning this soon after rest counts
inline constexpr double kPlacingSlack = 1.0;  // s: a PlacingSomething may end this long after G.end

// Extracts the placements of one episode, replacing that episode's rows, in one
// transaction (a savepoint when the caller already holds one). Returns how many rows.
// Throws Error(NotFound) for an unknown episode id.
size_t extract_placements(const db::Store& store, int64_t episode_id);

// Extracts for every episode that has no placement rows yet (call after ingest).
// Returns how many episodes were processed. On a read-only store it does nothing (returns
// 0): the reading commands read the placements there are.
size_t refresh_placements(const db::Store& store);

}  // namespace placekb::reasoner
