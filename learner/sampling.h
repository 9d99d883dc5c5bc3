// Seeded sampling of placement poses from a costmap's components (SPEC §5).
//
// A sample picks a component by weight, draws its position from the component's 2-D
// normal (through the Cholesky factor of its covariance) and its yaw from the
// component's von Mises (Best & Fisher 1979), so that many samples follow the mixture
// density the costmap describes. A spread F in (0, 1] scales every standard deviation
// by F (covariance F^2 S, von Mises concentration kappa / F^2) without touching the
// weights: a planner that wants tighter poses still gets each component in its share. The random
// numbers come from std::mt19937_64 through this file's own uniform and normal transforms (the
// standard library's distributions differ between implementations), so a seed gives the same poses
// on every platform and build.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "learner/model.h"

namespace placekb::learner {

struct Pose {
  double x = 0, y = 0, yaw = 0;  // yaw in (-pi, pi]
};

class Sampler {
 public:
  explicit Sampler(uint64_t seed = 0) : rng_(seed) {}

  void seed(uint64_t s) {
    rng_.seed(s);
    spare_ = false;
  }
  double uniform();                           // in (0, 1): 53 random bits, never 0 or 1
  double normal();                            // standard normal (polar Box-Muller)
  double von_mises(double mu, double kappa);  // in (-pi, pi]; uniform for kappa ~ 0

  // The index of a component drawn with probability proportional to its weight
  // (non-positive weights never). Error(InvalidArgument) for no positive weight.
  size_t pick(const std::vector<Component>& components);
  // A pose from one component, its deviations scaled by spread (see above).
  Pose draw(const Component& component, double spread = 1.0);
  // draw(components[pick(components)], spread); *picked (when given) is that index.
  // Error(InvalidArgument) for no components or no positive weight, or a spread that
  // check_spread() rejects.
  Pose sample(const std::vector<Component>& components, double spread = 1.0,
              size_t* picked = nullptr);
  std::vector<Pose> sample(const std::vector<Component>& components, size_t n, double spread = 1.0);

 private:
  std::mt19937_64 rng_;
  bool spare_ = false;
  double spare_value_ = 0;
};

// Error(InvalidArgument) unless 0 < spread <= 1.
void check_spread(double spread);

// n poses from a fresh Sampler(seed).
std::vector<Pose> sample_poses(const std::vector<Component>& components, size_t n, uint64_t seed,
                               double spread = 1.0);

}  // namespace placekb::learner
