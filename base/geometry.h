// Planar geometry shared by every layer: a pose on a surface, an axis-aligned box, yaw
// from a quaternion, map <-> surface frames.
#pragma once

namespace placekb {

// A planar pose: position in metres, yaw in radians about z.
struct Pose2D {
  double x, y, yaw;
};

// An axis-aligned box in the map frame.
struct Box {
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;
  bool empty() const { return !(xmax > xmin && ymax > ymin); }
};

// An angle wrapped to (-pi, pi]; -pi maps to +pi.
double wrap_angle(double a);

// Rotation about z of the quaternion (x, y, z, w) (need not be normalised), in (-pi, pi].
double yaw_from_quaternion(double qx, double qy, double qz, double qw);

// p (map frame) expressed in the planar frame of surface s (map frame): translate by
// -s.xy, rotate by -s.yaw; yaw relative = wrap(p.yaw - s.yaw).
Pose2D to_surface_frame(const Pose2D& p, const Pose2D& surface);
// The inverse: q (surface frame) back to the map frame.
Pose2D from_surface_frame(const Pose2D& q, const Pose2D& surface);

}  // namespace placekb
