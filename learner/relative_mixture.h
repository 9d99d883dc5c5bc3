// The pooled relative mixture of the arrangement model (SPEC §8), the one estimator behind
// its seats, its per-type models and its offsets.
//
// One type's placements are each taken into the frame of the seat they belong to (or the
// table's frame for shared objects) and modelled there by one planar mixture pooled over
// the seats. With seat weights w_s, the density in the map is
//   p(x) = sum_s w_s sum_k pi_k N(R_s (x - o_s); mu_k, S_k),
// the density a costmap with nothing placed describes, and what held-out scores measure.
//
// Each placement belongs to one seat (its assignment: given by the caller, or the seat
// whose frame puts it nearest the type's mean offset). Seats are half a metre and more
// apart while a type's placements at one seat spread over centimetres, so a placement's
// responsibility is all but one for its own seat; fitting with that assignment makes the
// mixture an ordinary planar mixture of the relative positions, fitted by the learner's
// one EM (learner/gmm.h, with its covariance floor), started from the learner's k-means.
//
// Model choice: k in 1..kmax and an eigenvalue floor (0.5, 1, 2, 4 cm standard deviation)
// by 5-fold held-out likelihood of p(x) (folds by episode where there are episodes),
// taking the simplest candidate within one standard error of the best. For one k the
// floors are fitted from the largest down, each warm-started from the previous one.
// Above kSelectMax placements the choice is made on a subsample of whole episodes (or
// rows) of that size, and only the chosen candidate is fitted on all of them.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "learner/gmm.h"

namespace placekb::learner::relmix {

inline constexpr double kFloors[] = {0.04, 0.02, 0.01, 0.005};  // candidate sd floors (m)
inline constexpr int kFolds = 5;
inline constexpr size_t kSelectMax = 1500;
// EM's tolerance on the mean log-likelihood: tighter than the thesis models' 1e-3 (SPEC
// §4), as the held-out scores of neighbouring floors differ by less than 1e-3 nats; at
// 1e-3 the thesis CSV's held-out mean drops from 1.50 to 1.46 nats.
inline constexpr double kTol = 1e-4;
// A von Mises of identical relative yaws would have an infinite concentration; demonstrated
// yaws are never that exact, so kappa stops at that of a mean resultant length of 0.9999.
inline constexpr double kMaxKappa = 5000;

// A seat's origin and facing; the table frame is o = 0, th = pi/2 (right = +x, forward = +y).
struct Frame {
  Eigen::Vector2d o = Eigen::Vector2d::Zero();
  double th = 1.5707963267948966;
};

// One type's placements as the mixture sees them.
struct Data {
  std::vector<Frame> frames;
  std::vector<Eigen::Vector2d> x;             // map positions
  std::vector<int> seat;                      // the frame each belongs to
  Points z;                                   // n x 2: position in its own seat's frame
  std::vector<std::optional<double>> yaw;     // map yaw (made relative to the seat's facing)
  std::vector<std::optional<int64_t>> group;  // episode, for the folds
  size_t size() const { return x.size(); }
};

// Data with the given seat per point (seat.size() == x.size(); with `refine`, only the
// start of the EM below), or, when seat is empty, each point at its most probable seat
// under EM over (seat, component) with a few components, started from the seat whose
// frame puts it nearest the type's mean relative position (from `hint`, else from the
// seat origins).
Data make_data(const std::vector<Frame>& frames, const std::vector<Eigen::Vector2d>& x,
               const std::vector<std::optional<double>>& yaw,
               const std::vector<std::optional<int64_t>>& group, std::vector<int> seat = {},
               std::optional<Eigen::Vector2d> hint = std::nullopt, bool refine = false);
Data subset(const Data& d, const std::vector<size_t>& idx);

struct Mix {
  std::vector<double> w;                       // per frame
  GaussianMixture rel;                         // in the seat frame
  std::vector<std::pair<double, double>> yaw;  // (mu, kappa) per component, relative to facing
  std::string choice;                          // e.g. "k=2 floor=0.01", "class"
};

// log p(x) for one map position.
double log_density(const Mix& m, const std::vector<Frame>& frames, const Eigen::Vector2d& x);

// Seat weights from the points' seats: (n_s + alpha q_s) / (n + alpha), alpha = 1.
std::vector<double> seat_weights(const Data& d, const std::vector<double>& q);

// The fold of each point: whole groups (episodes) when every point has one and there are at
// least two, else shuffled rows.
std::vector<int> folds(const Data& d, int nfold, uint64_t seed);

// The one Gaussian with floor `floor` (m) on its standard deviations: the seats' scoring
// model.
Mix fit_single(const Data& d, const std::vector<double>& q, double floor);

// Held-out log densities of the single-Gaussian model over the folds: their sum and count.
struct HeldOut {
  double sum = 0;
  size_t n = 0;
};
HeldOut cv_single(const Data& d, const std::vector<double>& q, double floor, uint64_t seed);

// Chooses and fits the mixture (see the file comment). `borrowed`: a class shape whose
// weights alone may be fitted, tried first as the simplest candidate. best_score: the best
// candidate's mean held-out log density. Per-component yaws from the points' components.
Mix select(const Data& d, const std::vector<double>& q, uint64_t seed, int kmax,
           const GaussianMixture* borrowed, double* best_score = nullptr);

// The borrowed shape with only its weights fitted to d.
Mix fit_borrowed(const Data& d, const std::vector<double>& q, const GaussianMixture& shape);

// Per-component von Mises of the relative yaws, each point at its component of maximum
// posterior under m.rel; returns those components.
std::vector<int> fit_yaws(Mix& m, const Data& d);

// Unbiased (ddof = 1) sample covariance; REQUIRES at least two points.
Eigen::Matrix2d sample_cov(const std::vector<Eigen::Vector2d>& pts);

}  // namespace placekb::learner::relmix
