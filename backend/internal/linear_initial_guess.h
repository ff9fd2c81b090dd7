#ifndef HSLAM_BACKEND_INTERNAL_LINEAR_INITIAL_GUESS_H_
#define HSLAM_BACKEND_INTERNAL_LINEAR_INITIAL_GUESS_H_

#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "backend/types.h"
#include "core/pose2.h"

namespace hslam::backend::internal {

// A pose-graph edge between the nodes at positions `from` and `to` of a node list;
// `robust` when the optimiser puts its robust loss on it.
struct IndexedEdge {
  int from = 0;
  int to = 0;
  Pose2 T_from_to;
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  bool robust = false;
};

// A starting point for the nonlinear optimisation in two linear least-squares steps, in the
// manner of LAGO (Carlone et al., "A fast and accurate approximation for planar pose graph
// optimization", IJRR 2014): the headings from the edges' relative yaws alone, each edge's
// 2 pi ambiguity resolved by the current headings; then the positions from the edges'
// translations turned by those headings. Each edge weighs by the inverse of its marginal yaw
// variance, then of its mean translational variance (isotropic, so that x and y share one
// factorisation). With a `loss` (may be null), both steps are solved once more with each
// robust edge's weights scaled by the loss' rho'(|r|^2) at the first guess, one iteration
// of reweighted least squares: the optimiser then starts with its reweighting mostly done.
// Fixed nodes keep their poses; a weak prior on the current poses keeps a part that no edge
// ties to a fixed node where it is. nullopt when a factorisation fails.
std::optional<std::vector<Pose2>> LinearInitialGuess(const std::vector<PoseGraphNode>& nodes,
                                                     const std::vector<IndexedEdge>& edges,
                                                     const ceres::LossFunction* loss);

}  // namespace hslam::backend::internal

#endif  // HSLAM_BACKEND_INTERNAL_LINEAR_INITIAL_GUESS_H_
