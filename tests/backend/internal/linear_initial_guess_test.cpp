#include "backend/internal/linear_initial_guess.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "tests/backend/simulated_pose_graph.h"
#include "tests/testing/test_support.h"

namespace hslam::backend::internal {
namespace {

using hslam::testing::PoseNear;

std::vector<IndexedEdge> Indexed(const std::vector<PoseGraphEdge>& edges) {
  std::vector<IndexedEdge> indexed;
  for (const PoseGraphEdge& edge : edges)
    indexed.push_back({edge.from, edge.to, edge.T_from_to, edge.information});
  return indexed;
}

// With exact edges the two linear steps are exact: from an odometry that drifted by metres
// and tenths of a radian, the guess is the true trajectory.
TEST(LinearInitialGuessTest, ExactEdgesGiveTheTrueTrajectory) {
  backend::testing::SimulatedPoseGraphOptions simulation;
  simulation.num_nodes = 600;
  simulation.num_loop_edges = 1800;
  simulation.box_steps = 19;
  simulation.noise_scale = 0.0;
  const backend::testing::SimulatedPoseGraph simulated =
      backend::testing::MakeSimulatedPoseGraph(simulation);
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<PoseGraphNode> nodes = {{0, simulated.truth[0], true}};
  for (int i = 1; i < simulation.num_nodes; ++i)
    nodes.push_back({i,
                     nodes.back().pose * Between(simulated.truth[i - 1], simulated.truth[i]) *
                         Pose2(0.05 * normal(rng), 0.05 * normal(rng), 0.01 * normal(rng)),
                     false});
  ASSERT_GT((nodes.back().pose.translation() - simulated.truth.back().translation()).norm(), 1.0);

  const std::optional<std::vector<Pose2>> guess =
      LinearInitialGuess(nodes, Indexed(simulated.edges), nullptr);
  ASSERT_TRUE(guess.has_value());
  for (int i = 0; i < simulation.num_nodes; ++i)
    ASSERT_TRUE(PoseNear((*guess)[i], simulated.truth[i], 1e-6, 1e-7)) << i;
}

// Fixed nodes keep their poses; a pair that no edge ties to a fixed node takes the shape
// its edge says about its own centre (the weak prior), instead of drifting off.
TEST(LinearInitialGuessTest, FixedNodesStayAndAnUnanchoredPartKeepsItsPlace) {
  const std::vector<PoseGraphNode> nodes = {{0, Pose2(0, 0, 0), true},
                                            {1, Pose2(1.2, 0.1, 0.1), false},
                                            {2, Pose2(5, 5, 0), true},
                                            {3, Pose2(10, 0, 0), false},
                                            {4, Pose2(11, 0, 0.2), false}};
  const std::vector<IndexedEdge> edges = {{0, 1, Pose2(1, 0, 0), Eigen::Matrix3d::Identity()},
                                          {1, 2, Pose2(4, 5, 0), Eigen::Matrix3d::Identity()},
                                          {3, 4, Pose2(2, 0, 0), Eigen::Matrix3d::Identity()}};
  const std::optional<std::vector<Pose2>> guess = LinearInitialGuess(nodes, edges, nullptr);
  ASSERT_TRUE(guess.has_value());
  EXPECT_TRUE(PoseNear((*guess)[0], nodes[0].pose, 0.0, 0.0));
  EXPECT_TRUE(PoseNear((*guess)[2], nodes[2].pose, 0.0, 0.0));
  EXPECT_TRUE(PoseNear((*guess)[1], Pose2(1, 0, 0), 1e-9, 1e-9));
  EXPECT_TRUE(PoseNear(Between((*guess)[3], (*guess)[4]), Pose2(2, 0, 0), 1e-6, 1e-6));
  const Eigen::Vector2d centre = 0.5 * ((*guess)[3].translation() + (*guess)[4].translation());
  EXPECT_LT((centre - Eigen::Vector2d(10.5, 0.0)).norm(), 1e-6);
}

}  // namespace
}  // namespace hslam::backend::internal
