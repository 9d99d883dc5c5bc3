// Seeded sampling of placement poses from a costmap's components (SPEC §5).
//
// A sample picks a component by weight, draws its position from the component's 2-D
// normal (through the Cholesky factor of its covariance) and its yaw from the
// component's von Mises (Best & Fisher 1979). The random numbers come from
// std::mt19937_64 through this file's own uniform and normal transforms (the standard
// library's distributions differ between implementations), so a seed gives the same
// poses on every platform and build.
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

  // Error(InvalidArgument) for no components or no positive weight.
  Pose sample(const std::vector<Component>& components);
  std::vector<Pose> sample(const std::vector<Component>& components, size_t n);

 private:
  std::mt19937_64 rng_;
  bool spare_ = false;
  double spare_value_ = 0;
};

// n poses from a fresh Sampler(seed).
std::vector<Pose> sample_poses(const std::vector<Component>& components, size_t n, uint64_t seed);

}  // namespace placekb::learner
