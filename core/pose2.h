#ifndef HSLAM_CORE_POSE2_H_
#define HSLAM_CORE_POSE2_H_

#include <Eigen/Core>
#include <cmath>
#include <ostream>

namespace hslam {

// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

// A rigid motion of the plane, SE(2): translation (x, y) in metres and heading in
// radians, always kept wrapped to (-pi, pi]. `a * b` is "b expressed in a's frame
// mapped to a's parent frame": T_world_b = T_world_a * T_a_b.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  Pose2() = default;
  Pose2(double x_m, double y_m, double yaw_rad) : x(x_m), y(y_m), yaw(WrapAngle(yaw_rad)) {}

  static Pose2 Identity() { return Pose2(); }

  Pose2 operator*(const Pose2& other) const;
  Eigen::Vector2d operator*(const Eigen::Vector2d& point) const;
  Pose2 Inverse() const;
  Eigen::Vector2d translation() const { return {x, y}; }
  double Norm() const { return std::hypot(x, y); }
};

// The motion from `from` to `to` in `from`'s frame: from^-1 * to.
Pose2 Between(const Pose2& from, const Pose2& to);

// Interpolates between two poses (translation linearly, heading along the shorter arc);
// t = 0 gives `a`, t = 1 gives `b`.
Pose2 Interpolate(const Pose2& a, const Pose2& b, double t);

std::ostream& operator<<(std::ostream& os, const Pose2& pose);

}  // namespace hslam

#endif  // HSLAM_CORE_POSE2_H_
