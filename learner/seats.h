// How the arrangement model learns its seats (SPEC §8), from the dish and cutlery
// placements of one key.
//
// With episodes: in each episode, dishes whose footprints overlap are one place setting
// and each cutlery piece joins the nearest dish; the settings are clustered by average
// linkage that never merges two settings of one episode (so episodes that each set 2 of 6
// seats teach all 6). Without episodes: average linkage of the pooled placements. Every
// cut of the dendrogram (1..max_seats seats) is a candidate: its seats face across the
// nearest edge of the table box (the surface if known, else the placements' extent), its
// origins and per-type offsets are aligned by least squares (the dish mean is the origin),
// candidates whose mean place settings would overlap are dropped, and the rest are scored
// by the held-out likelihood of the pooled relative model (learner/relative_mixture.h,
// one Gaussian per type with a 1 cm floor, each placement at its candidate seat); the best
// wins.
//
// Many settings (thousands of episodes) are first merged into at most kMaxLinked groups
// of nearby settings that share no episode, so the linkage stays quadratic in that bound
// and the whole grows linearly with the data.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "base/geometry.h"
#include "learner/arrangement.h"
#include "learner/relative_mixture.h"

namespace placekb::learner::seats {

inline constexpr size_t kMaxLinked = 600;

struct Point {
  Eigen::Vector2d x;
  std::string type;
  std::optional<double> yaw;
  std::optional<int64_t> ep;
  size_t src = 0;  // its index in the caller's points
};

struct Layout {
  std::vector<relmix::Frame> frames;
  std::vector<double> cnt;                            // dish and cutlery placements per seat
  std::map<std::string, Eigen::Vector2d> offset;      // per type, its mean in the seat frame
  std::map<std::string, std::optional<double>> ryaw;  // per type, its mean yaw - facing
  std::vector<int> lab;                               // the seat of each point
};

// REQUIRES: P is not empty.
Layout find_seats(const std::vector<Point>& P, const Box& box, const ClassTable& classes,
                  const FootprintTable& fp, const ArrangementOptions& opt);

// Seat counts + 1, normalised: the seat prior of every seat-bound mixture.
std::vector<double> smoothed(const std::vector<double>& cnt);

}  // namespace placekb::learner::seats
