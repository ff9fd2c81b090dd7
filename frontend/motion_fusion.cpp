#include "frontend/motion_fusion.h"

#include <Eigen/Cholesky>

namespace hslam::frontend {

Pose2 FuseMotions(const Pose2& a, const Eigen::Matrix3d& information_a, const Pose2& b,
                  const Eigen::Matrix3d& information_b) {
  const Eigen::Vector3d va(a.x, a.y, 0.0);
  const Eigen::Vector3d vb(b.x, b.y, WrapAngle(b.yaw - a.yaw));
  const Eigen::Matrix3d sum = information_a + information_b;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(sum);
  if (ldlt.info() != Eigen::Success || !(sum.trace() > 0.0)) return a;
  const Eigen::Vector3d fused = ldlt.solve(information_a * va + information_b * vb);
  if (!fused.allFinite()) return a;
  return Pose2(fused.x(), fused.y(), a.yaw + fused.z());
}

Eigen::Matrix3d MotionGuessInformation(const Pose2& motion, double base_m, double per_metre,
                                       double base_rad, double per_metre_rad, double per_rad) {
  const double distance = motion.Norm();
  const double sigma_xy = base_m + per_metre * distance;
  const double sigma_yaw = base_rad + per_metre_rad * distance + per_rad * std::abs(motion.yaw);
  return Eigen::Vector3d(1.0 / (sigma_xy * sigma_xy), 1.0 / (sigma_xy * sigma_xy),
                         1.0 / (sigma_yaw * sigma_yaw))
      .asDiagonal();
}

}  // namespace hslam::frontend
