#ifndef HSLAM_BACKEND_TYPES_H_
#define HSLAM_BACKEND_TYPES_H_

#include <Eigen/Core>

#include "core/pose2.h"

namespace hslam::backend {

// A keyframe of the pose graph: its pose in the map frame (T_map_node). A fixed node is
// held constant by the optimiser.
struct PoseGraphNode {
  int id = 0;
  Pose2 pose;
  bool fixed = false;
};

// A relative-pose constraint between two nodes: the measured pose of `to` in `from`'s
// frame, T_from_to = T_map_from^-1 * T_map_to, with its information matrix (inverse
// covariance of (x, y, yaw) in `from`'s frame: symmetric positive definite). Loop edges
// get the optimiser's robust loss; sequential edges (odometry between consecutive
// keyframes) do not.
struct PoseGraphEdge {
  enum Kind { kSequential, kLoop };

  int from = 0;
  int to = 0;
  Pose2 T_from_to;
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  Kind kind = kSequential;
  // Loop edges only: whether the optimiser puts its robust loss on it. A closure of a large
  // drift, confirmed, is not: the loss would all but ignore the metres it has to pull.
  bool robust = true;
};

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_TYPES_H_
