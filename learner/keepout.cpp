#include "learner/keepout.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "learner/gaussian.h"

namespace placekb::learner {

bool overlaps_keepout(const Footprint& f, const Pose& p, const std::vector<Keepout>& ko) {
  for (const auto& k : ko) {
    const Footprint other = k.yaw ? k.footprint : without_yaw(k.footprint);
    if (footprints_overlap(f, p, other, {k.x, k.y, k.yaw.value_or(0.0)})) return true;
  }
  return false;
}

std::optional<Pose> sample_avoiding(const std::vector<Component>& components, const Footprint& self,
                                    const std::vector<Keepout>& keepout, Sampler& sampler,
                                    double spread, size_t* component) {
  check_spread(spread);
  bool any = false;
  for (const auto& c : components) any = any || c.weight > 0;
  if (!any) return std::nullopt;
  for (int t = 0; t < kMaxTries; ++t) {
    // The component is drawn again on every try: keeping a masked draw's component and
    // redrawing only its position would hand a mostly masked component the share of the
    // free components, and the poses would not follow the mixture on the free space.
    size_t j = 0;
    const Pose p = sampler.sample(components, spread, &j);
    if (overlaps_keepout(self, p, keepout)) continue;
    if (component) *component = j;
    return p;
  }
  return std::nullopt;
}

int dominant_component(const std::vector<Component>& components, const Eigen::Vector2d& p) {
  int best = -1;
  double bv = -std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < components.size(); ++j) {
    const auto& c = components[j];
    if (!(c.weight > 0)) continue;
    const auto term = log_density_term(c);
    const double v = term ? (*term)(p.x(), p.y()) : -std::numeric_limits<double>::infinity();
    if (v > bv || best < 0) bv = v, best = static_cast<int>(j);
  }
  return best;
}

bool in_keepout(const std::vector<Component>& components, const Footprint& self,
                const std::vector<Keepout>& keepout, double x, double y) {
  if (keepout.empty()) return false;
  const int j = dominant_component(components, Eigen::Vector2d(x, y));
  const bool yawed = j >= 0 && components[static_cast<size_t>(j)].yaw_kappa > 0;
  const Footprint f = yawed ? self : without_yaw(self);
  return overlaps_keepout(f, {x, y, yawed ? components[static_cast<size_t>(j)].yaw_mu : 0.0},
                          keepout);
}

void mask_grid(Grid& g, const std::vector<Component>& components, const Footprint& self,
               const std::vector<Keepout>& keepout) {
  if (keepout.empty()) return;
  // Only cells near a keep-out object can overlap it: test those.
  double reach = std::max(self.length, self.width);
  for (const auto& k : keepout)
    reach = std::max(reach, std::hypot(k.footprint.length, k.footprint.width));
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      double& v = g.values[static_cast<size_t>(r) * g.cols + c];
      if (v == 0) continue;
      const Eigen::Vector2d p = g.centre(r, c);
      bool near = false;
      for (const auto& k : keepout) near = near || std::hypot(p.x() - k.x, p.y() - k.y) < reach;
      if (near && in_keepout(components, self, keepout, p.x(), p.y())) v = 0;
    }
}

}  // namespace placekb::learner
