#ifndef HSLAM_FRONTEND_MOTION_FUSION_H_
#define HSLAM_FRONTEND_MOTION_FUSION_H_

#include <Eigen/Core>

#include "core/pose2.h"

namespace hslam::frontend {

// Fuses two estimates of one relative motion per direction, by their information
// matrices: (I_a + I_b)^-1 (I_a a + I_b b), with b's heading taken relative to a's so the
// angle never wraps. Where one estimate carries no information (a corridor's long axis
// for a scan match) the other one decides; where both do, they are averaged by certainty.
Pose2 FuseMotions(const Pose2& a, const Eigen::Matrix3d& information_a, const Pose2& b,
                  const Eigen::Matrix3d& information_b);

// A diagonal information matrix for a motion guess whose standard deviations grow with
// the motion: sigma_xy = base_m + per_metre * |t|, sigma_yaw = base_rad + per_metre_rad *
// |t| + per_rad * |yaw|.
Eigen::Matrix3d MotionGuessInformation(const Pose2& motion, double base_m, double per_metre,
                                       double base_rad, double per_metre_rad, double per_rad);

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_MOTION_FUSION_H_
