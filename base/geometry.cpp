#include "base/geometry.h"

#include <cmath>
#include <numbers>

namespace placekb {

double wrap_angle(double a) {
  constexpr double pi = std::numbers::pi;
  if (!std::isfinite(a)) return a;
  if (a > -pi && a <= pi) return a;      // the common case, exact
  double r = std::remainder(a, 2 * pi);  // in [-pi, pi]
  if (r <= -pi) r += 2 * pi;
  return r;
}

double yaw_from_quaternion(double qx, double qy, double qz, double qw) {
  // atan2 is scale-invariant in its two arguments only when both scale by |q|^2, which
  // holds here: no normalisation needed. atan2 returns [-pi, pi]; -pi becomes +pi.
  double siny = 2.0 * (qw * qz + qx * qy);
  double cosy = qw * qw + qx * qx - qy * qy - qz * qz;
  return wrap_angle(std::atan2(siny, cosy));
}

Pose2D to_surface_frame(const Pose2D& p, const Pose2D& s) {
  double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  double dx = p.x - s.x, dy = p.y - s.y;
  return {c * dx + sn * dy, -sn * dx + c * dy, wrap_angle(p.yaw - s.yaw)};
}

Pose2D from_surface_frame(const Pose2D& q, const Pose2D& s) {
  double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  return {s.x + c * q.x - sn * q.y, s.y + sn * q.x + c * q.y, wrap_angle(q.yaw + s.yaw)};
}

}  // namespace placekb
