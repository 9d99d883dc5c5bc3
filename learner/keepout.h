// The keep-out (SPEC §8): the placed objects' footprints, which a new object must not
// overlap. Sampling under a keep-out rejects a masked draw as a whole and draws again,
// component included (SPEC §5), so the accepted poses follow the costmap's mixture
// restricted to the free space; grids and value lookups report 0 where the new object
// would overlap.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "learner/footprint.h"
#include "learner/grid.h"
#include "learner/model.h"
#include "learner/sampling.h"

namespace placekb::learner {

struct Keepout {
  std::string type;
  double x = 0, y = 0;
  std::optional<double> yaw;
  Footprint footprint;  // the type's; a box without yaw counts as its circumscribed circle
};

// Whether footprint f at pose p overlaps any keep-out object.
bool overlaps_keepout(const Footprint& f, const Pose& p, const std::vector<Keepout>& keepout);

// Draws before a keep-out sample gives up: a costmap whose free space holds less than
// about 1/kMaxTries of its mass is as good as full.
inline constexpr int kMaxTries = 200;

// A pose drawn as Sampler::sample draws it (component by weight, deviations scaled by
// spread) whose footprint `self` overlaps no keep-out object; a draw that overlaps is
// discarded and the next one starts again from the choice of component. nullopt when
// kMaxTries draws overlapped or no component has a positive weight.
// `component` (when given) is set to the index in `components` the pose was drawn from.
// Error(InvalidArgument) for a spread outside (0, 1].
std::optional<Pose> sample_avoiding(const std::vector<Component>& components, const Footprint& self,
                                    const std::vector<Keepout>& keepout, Sampler& sampler,
                                    double spread = 1.0, size_t* component = nullptr);

// The component of highest weighted density at p (-1 for none): whose mean yaw a grid
// cell or a value lookup uses for the new object's footprint.
int dominant_component(const std::vector<Component>& components, const Eigen::Vector2d& p);
// Sets to 0 every cell where the new object (footprint self, at the yaw of the cell's
// dominant component; a circle where that yaw is uniform) would overlap a keep-out object.
void mask_grid(Grid& grid, const std::vector<Component>& components, const Footprint& self,
               const std::vector<Keepout>& keepout);
// Whether the new object at (x, y) overlaps the keep-out (yaw as for mask_grid).
bool in_keepout(const std::vector<Component>& components, const Footprint& self,
                const std::vector<Keepout>& keepout, double x, double y);

}  // namespace placekb::learner
