#ifndef HSLAM_CORE_TRAJECTORY_IO_H_
#define HSLAM_CORE_TRAJECTORY_IO_H_

#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/status.h"

namespace hslam {

struct StampedPose {
  double time_s = 0.0;
  Pose2 pose;
};
using Trajectory = std::vector<StampedPose>;

// TUM trajectory format: one line per pose, "t x y z qx qy qz qw" (z = 0, rotation about
// z only). Lines starting with '#' are comments. Written atomically.
Status WriteTumTrajectory(const std::string& path, const Trajectory& trajectory);
std::string FormatTumTrajectory(const Trajectory& trajectory);
// Reads a TUM file; the yaw is taken from the quaternion (roll/pitch ignored). Errors name
// file:line; absurd values are errors: a time stamp beyond the year 2100, a coordinate
// beyond 1e7 m, a quaternion whose norm is not 1 (within 1e-2). Poses are returned in file
// order.
Status ReadTumTrajectory(const std::string& path, Trajectory* trajectory);

}  // namespace hslam

#endif  // HSLAM_CORE_TRAJECTORY_IO_H_
