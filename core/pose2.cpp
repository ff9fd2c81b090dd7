#include "core/pose2.h"

namespace hslam {

double WrapAngle(double angle_rad) {
  if (angle_rad > -M_PI && angle_rad <= M_PI) return angle_rad;
  double wrapped = std::remainder(angle_rad, 2.0 * M_PI);  // in [-pi, pi]
  if (wrapped <= -M_PI) wrapped += 2.0 * M_PI;
  return wrapped;
}

Pose2 Pose2::operator*(const Pose2& other) const {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  return Pose2(x + c * other.x - s * other.y, y + s * other.x + c * other.y, yaw + other.yaw);
}

Eigen::Vector2d Pose2::operator*(const Eigen::Vector2d& point) const {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  return {x + c * point.x() - s * point.y(), y + s * point.x() + c * point.y()};
}

Pose2 Pose2::Inverse() const {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  return Pose2(-c * x - s * y, s * x - c * y, -yaw);
}

Pose2 Between(const Pose2& from, const Pose2& to) { return from.Inverse() * to; }

Pose2 Interpolate(const Pose2& a, const Pose2& b, double t) {
  return Pose2(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.yaw + t * WrapAngle(b.yaw - a.yaw));
}

std::ostream& operator<<(std::ostream& os, const Pose2& pose) {
  return os << "(" << pose.x << ", " << pose.y << ", " << pose.yaw << ")";
}

}  // namespace hslam
