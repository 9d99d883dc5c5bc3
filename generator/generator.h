// placekb::generator — synthetic VR table-setting demonstrations (issue 6, SPEC §1.1, §1.3).
//
// The kitchen, seats, episode families, habits and noise are documented in
// docs/generator.md; the layout constants here are derived from the thesis data
// (thesis_placements.csv from-x/from-y and the BowlLarge to-x/to-y clusters).
//
// Output per episode, in GenOptions::out_dir:
//   EventData_<name>.json  robcog-events/1 (entities with kinds, events with times)
//   RawData_<name>.json    newer pose form, one JSON document per line; every entity once
//                          at t = start, afterwards only entities that moved since their
//                          last logged pose, at a per-episode frame rate in [30, 90] Hz.
//
// Determinism: the same GenOptions give byte-identical files and an identical
// GroundTruth. Randomness is std::mt19937_64 (fully specified by the standard) turned
// into uniforms and normals by our own code (not std::*_distribution, whose output is
// implementation-defined); the only platform dependence left is libm (sin, cos, log).
// Episode i draws from its own stream seeded from (seed, i), so episode i does not
// change when --episodes changes, as long as it keeps its family and index.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace placekb::generator {

struct GenOptions {
  std::string out_dir;  // generate() writes here (created if missing)
  int episodes = 36;    // >= 1; the four families in the thesis's proportions 5:11:9:11
  uint64_t seed = 1;
  bool seats_random = false;  // destinations uniform on the table: no structure to learn
  // The arrangement model's test data (issue 12). The layout's seats: the first
  // table_seats of layout_seats(6). Full-breakfast episodes set min..max of them
  // (0 = the thesis-like 2..4); the one-person families keep their seats. Every seat of an
  // episode moves by N(0, seat_jitter) m in x and y and N(0, facing_jitter_deg) in facing.
  // The defaults reproduce the files of earlier versions exactly.
  int table_seats = 4;
  int min_seats_per_episode = 0, max_seats_per_episode = 0;
  double seat_jitter = 0, facing_jitter_deg = 0;
  // Called after each episode with (episodes done, total); may be empty.
  std::function<void(int, int)> progress;
};

// The key every generated episode carries. One human for all families so that
// learning pools them, the same key as thesis_placements.csv.
inline constexpr const char* kKitchen = "KITCHEN";
inline constexpr const char* kHuman = "THOMAS";
inline constexpr const char* kContext = "TABLE-SETTING";
inline constexpr const char* kTable = "rectangular_table";

// A surface entity: centre pose (yaw only) and size. Objects rest on its top face,
// z = z + size_z / 2.
struct Surface {
  std::string id, cls;
  double x, y, z, yaw;
  double size_x, size_y, size_z;
  double top() const { return z + size_z / 2; }
};

// A place setting at the table. (x, y) is where the person's bowl (and plate) goes;
// facing is the yaw of the direction from the person into the table, perpendicular to
// the near edge. "Right" of the person is (sin facing, -cos facing).
struct Seat {
  std::string name;
  double x, y, facing;
  std::string near_edge;  // "x_max", "x_min" or "y_min" of the table
};

const Surface& island_table();                   // id "IslandArea"
const std::vector<Surface>& storage_surfaces();  // drawers and fridge shelves
const std::vector<Seat>& seats();                // four seats
// The first n (1..6) seats of the generator's largest layout: seats(), then left_top
// (-1.148, 1.772, facing 0) and top_end (-0.910, 2.900, facing -pi/2).
std::vector<Seat> layout_seats(int n);

enum class Family { HumanMuesli, RobMuesli, RightSideTableMuesli, FullBreakfastSetup };
inline constexpr std::array<Family, 4> kFamilies = {Family::HumanMuesli, Family::RobMuesli,
                                                    Family::RightSideTableMuesli,
                                                    Family::FullBreakfastSetup};
const char* family_name(Family f);  // "human-muesli", ..., "full_breakfast_setup"
// Episodes per family for n episodes: proportional to 5:11:9:11 (largest remainder,
// ties to the earlier family); exactly the thesis's counts for n = 36.
std::array<int, 4> family_counts(int n);

// One moved object: what a correct placement extraction must recover.
struct PlacementTruth {
  std::string object, type;  // entity id and class
  std::string storage;       // id of the storage surface it was taken from
  double from_x, from_y, from_z, from_yaw;
  std::string destination;  // "IslandArea"
  double to_x, to_y, to_z, to_yaw;
  std::string hand;    // id of the grasping hand
  std::string arm;     // "LEFT" or "RIGHT"
  int seat = -1;       // index into seats(); -1 for shared items and with seats_random
  double grasp_start;  // GraspingSomething start
  double rest;         // GraspingSomething end = PlacingSomething end
};

struct EpisodeTruth {
  std::string name;  // episode name and file id, e.g. "full_breakfast_setup_3"
  Family family;
  std::vector<int> seats;  // seats set in this episode (empty with seats_random)
  double start = 0, end = 0, rate_hz = 0;
  std::string left_hand, right_hand;  // hand entity ids
  std::vector<PlacementTruth> placements;
  uint64_t samples = 0;  // pose samples (entity entries) in RawData
};

struct GroundTruth {
  GenOptions options;
  std::vector<EpisodeTruth> episodes;
  uint64_t files = 0;    // files written (0 from ground_truth())
  uint64_t samples = 0;  // pose samples over all episodes
};

// Writes the episodes' files into opts.out_dir and returns their ground truth.
// Throws placekb::Error (Usage for bad options, Internal for I/O failures).
GroundTruth generate(const GenOptions& opts);

// The same ground truth as generate(opts), without writing anything.
GroundTruth ground_truth(const GenOptions& opts);

// The names generate gives n episodes, in its order ("human-muesli_1", ...), without
// simulating any: what a caller needs to know the files generate will write.
std::vector<std::string> episode_names(int n);

}  // namespace placekb::generator
