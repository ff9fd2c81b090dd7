#include "backend/pose_graph_2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "core/g2o_io.h"
#include "tests/backend/simulated_pose_graph.h"
#include "tests/testing/test_support.h"

namespace hslam::backend {
namespace {

using hslam::testing::PoseNear;

// Information of an edge with these standard deviations (metres, metres, radians).
Eigen::Matrix3d Information(double sigma_xy_m, double sigma_yaw_rad) {
  return Eigen::Vector3d(1.0 / (sigma_xy_m * sigma_xy_m), 1.0 / (sigma_xy_m * sigma_xy_m),
                         1.0 / (sigma_yaw_rad * sigma_yaw_rad))
      .asDiagonal();
}

const Eigen::Matrix3d kInformation = Information(0.05, 0.01);

PoseGraphEdge Edge(int from, int to, const Pose2& T_from_to,
                   PoseGraphEdge::Kind kind = PoseGraphEdge::kSequential,
                   const Eigen::Matrix3d& information = kInformation) {
  PoseGraphEdge edge;
  edge.from = from;
  edge.to = to;
  edge.T_from_to = T_from_to;
  edge.information = information;
  edge.kind = kind;
  return edge;
}

// A 5 m square walked counter-clockwise from the origin in 0.5 m steps, 10 nodes a side;
// a corner node already has the next side's heading (0, pi/2, pi, -pi/2).
std::vector<Pose2> SquareTruth() {
  const double kCorners[4][2] = {{0, 0}, {5, 0}, {5, 5}, {0, 5}};
  std::vector<Pose2> truth;
  for (int side = 0; side < 4; ++side) {
    const double yaw = side * M_PI / 2.0;
    for (int k = 0; k < 10; ++k)
      truth.push_back(Pose2(kCorners[side][0] + 0.5 * k * std::cos(yaw),
                            kCorners[side][1] + 0.5 * k * std::sin(yaw), yaw));
  }
  return truth;
}

// Dead reckoning through the true motions, each perturbed by seeded noise.
std::vector<Pose2> NoisyOdometry(const std::vector<Pose2>& truth, double sigma_xy_m,
                                 double sigma_yaw_rad, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Pose2> poses = {truth[0]};
  for (size_t i = 0; i + 1 < truth.size(); ++i)
    poses.push_back(
        poses.back() * Between(truth[i], truth[i + 1]) *
        Pose2(sigma_xy_m * normal(rng), sigma_xy_m * normal(rng), sigma_yaw_rad * normal(rng)));
  return poses;
}

// The square with exact sequential edges (odometry-like information: 1 cm, 0.002 rad) and
// one exact loop edge 39 -> 0 (5 cm, 0.01 rad), nodes at `initial`.
void BuildSquare(const std::vector<Pose2>& truth, const std::vector<Pose2>& initial,
                 PoseGraph2D* graph) {
  for (int i = 0; i < static_cast<int>(truth.size()); ++i)
    ASSERT_TRUE(graph->AddNode({i, initial[i], false}).ok());
  for (int i = 0; i + 1 < static_cast<int>(truth.size()); ++i)
    ASSERT_TRUE(graph
                    ->AddEdge(Edge(i, i + 1, Between(truth[i], truth[i + 1]),
                                   PoseGraphEdge::kSequential, Information(0.01, 0.002)))
                    .ok());
  ASSERT_TRUE(graph->AddEdge(Edge(39, 0, Between(truth[39], truth[0]), PoseGraphEdge::kLoop)).ok());
}

double MaxPositionError(const PoseGraph2D& graph, const std::vector<Pose2>& truth) {
  double worst = 0.0;
  for (int i = 0; i < static_cast<int>(truth.size()); ++i)
    worst = std::max(worst, (graph.NodePose(i).translation() - truth[i].translation()).norm());
  return worst;
}

// Tolerances tight enough that two optimisations of one problem from different starts
// meet within 1e-9: no cost test (the cost is quadratic in the error, so a relative cost
// change of 1e-16 still leaves 1e-8 in the poses), steps down to rounding.
PoseGraphOptions TightOptions() {
  PoseGraphOptions options;
  options.max_iterations = 200;
  options.function_tolerance = 0.0;
  options.parameter_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  return options;
}

TEST(PoseGraphOptionsTest, DefaultsAreValidAndBadValuesNamed) {
  std::string why;
  EXPECT_TRUE(PoseGraphOptions().IsValid(&why)) << why;
  const auto expect_invalid = [](PoseGraphOptions options, const std::string& needle) {
    std::string reason;
    EXPECT_FALSE(options.IsValid(&reason));
    EXPECT_NE(reason.find(needle), std::string::npos) << reason;
  };
  PoseGraphOptions options;
  options.max_iterations = 0;
  expect_invalid(options, "max_iterations");
  options = PoseGraphOptions();
  options.function_tolerance = -1.0;
  expect_invalid(options, "tolerances");
  options = PoseGraphOptions();
  options.parameter_tolerance = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(options, "tolerances");
  options = PoseGraphOptions();
  options.initial_trust_region_radius = 0.0;
  expect_invalid(options, "initial_trust_region_radius");
  options = PoseGraphOptions();
  options.loop_loss_scale = 0.0;
  expect_invalid(options, "loop_loss_scale");
  options = PoseGraphOptions();
  options.num_threads = 0;
  expect_invalid(options, "num_threads");
  options.num_threads = 1000;  // no machine has that many cores to give one graph
  expect_invalid(options, "num_threads");
  options = PoseGraphOptions();
  options.linear_initial_guess_min_nodes = -1;
  expect_invalid(options, "linear_initial_guess_min_nodes");
}

TEST(PoseGraph2DTest, TwoNodesMeetTheInformationWeightedMean) {
  // Two measurements of the same motion along x: 1 m with weight 1, 2 m with weight 3;
  // the least-squares answer is their weighted mean, 1.75 m.
  PoseGraph2D graph(TightOptions());
  ASSERT_TRUE(graph.AddNode({0, Pose2(), false}).ok());
  ASSERT_TRUE(graph.AddNode({1, Pose2(0.3, -0.4, 0.2), false}).ok());
  ASSERT_TRUE(graph.AddNode({2, Pose2(7, 7, 1), false}).ok());  // no edges: stays put
  ASSERT_TRUE(graph
                  .AddEdge(Edge(0, 1, Pose2(1, 0, 0), PoseGraphEdge::kSequential,
                                Eigen::Matrix3d::Identity()))
                  .ok());
  ASSERT_TRUE(graph
                  .AddEdge(Edge(0, 1, Pose2(2, 0, 0), PoseGraphEdge::kSequential,
                                3.0 * Eigen::Matrix3d::Identity()))
                  .ok());
  PoseGraphSummary summary;
  ASSERT_TRUE(graph.Optimize(&summary).ok());
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_GT(summary.iterations, 0);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  // The cost is flat to rounding within ~1e-8 of a non-zero-residual optimum (its change
  // there is below 1e-16 of it), so that is as near as any step can tell.
  EXPECT_TRUE(PoseNear(graph.NodePose(1), Pose2(1.75, 0, 0), 1e-7, 1e-7));
  EXPECT_TRUE(PoseNear(graph.NodePose(2), Pose2(7, 7, 1), 0.0, 0.0));
  // Residual cost: 1/2 (1 * 0.75^2 + 3 * 0.25^2).
  EXPECT_NEAR(summary.final_cost, 0.5 * (0.5625 + 0.1875), 1e-12);
  EXPECT_NEAR(graph.EdgeResidualChi2(0), 0.5625, 1e-7);
  EXPECT_NEAR(graph.EdgeResidualChi2(1), 0.1875, 1e-7);
}

TEST(PoseGraph2DTest, MeasurementIsInTheFromNodesFrame) {
  // Node 0 fixed at (1, 1) facing +y: 1 m ahead of it is (1, 2).
  PoseGraph2D graph(TightOptions());
  ASSERT_TRUE(graph.AddNode({0, Pose2(1, 1, M_PI / 2), false}).ok());
  ASSERT_TRUE(graph.AddNode({1, Pose2(), false}).ok());
  ASSERT_TRUE(graph.AddEdge(Edge(0, 1, Pose2(1, 0, 0.25))).ok());
  ASSERT_TRUE(graph.Optimize().ok());
  EXPECT_TRUE(PoseNear(graph.NodePose(1), Pose2(1, 2, M_PI / 2 + 0.25), 1e-9, 1e-9));
}

TEST(PoseGraph2DTest, SquareLoopRecoversGroundTruth) {
  const std::vector<Pose2> truth = SquareTruth();
  // Noisy odometry as the initial guess, exact edges: the optimum is the truth.
  const std::vector<Pose2> initial = NoisyOdometry(truth, 0.05, 0.03, 7);
  PoseGraph2D graph;
  BuildSquare(truth, initial, &graph);
  ASSERT_GT(MaxPositionError(graph, truth), 0.5);
  PoseGraphSummary summary;
  ASSERT_TRUE(graph.Optimize(&summary).ok());
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_LT(summary.final_cost, 1e-12);
  for (int i = 0; i < 40; ++i) EXPECT_TRUE(PoseNear(graph.NodePose(i), truth[i], 1e-6, 1e-6)) << i;
}

TEST(PoseGraph2DTest, LoopEdgeClosesTheOdometryDrift) {
  // Noisy odometry as edges (2 cm, 0.01 rad per step) and one exact, confident loop edge:
  // the end of the loop comes back to where the loop edge puts it, and no node ends up
  // further from the truth than dead reckoning left the worst one.
  const std::vector<Pose2> truth = SquareTruth();
  const std::vector<Pose2> odometry = NoisyOdometry(truth, 0.02, 0.01, 3);
  PoseGraph2D graph;
  for (int i = 0; i < 40; ++i) ASSERT_TRUE(graph.AddNode({i, odometry[i], false}).ok());
  for (int i = 0; i < 39; ++i)
    ASSERT_TRUE(graph
                    .AddEdge(Edge(i, i + 1, Between(odometry[i], odometry[i + 1]),
                                  PoseGraphEdge::kSequential, Information(0.02, 0.01)))
                    .ok());
  ASSERT_TRUE(graph
                  .AddEdge(Edge(39, 0, Between(truth[39], truth[0]), PoseGraphEdge::kLoop,
                                Information(0.001, 0.001)))
                  .ok());
  const double drift = MaxPositionError(graph, truth);
  ASSERT_GT((odometry[39].translation() - truth[39].translation()).norm(), 0.2);
  ASSERT_TRUE(graph.Optimize().ok());
  EXPECT_TRUE(PoseNear(graph.NodePose(39), truth[39], 2e-3, 1e-3));
  EXPECT_LT(MaxPositionError(graph, truth), drift);
}

TEST(PoseGraph2DTest, AnglesWrapAcrossPi) {
  // Node 0 at 3.1 rad turning by +0.2 rad: node 1 lies at 3.3 - 2 pi. Its initial guess
  // is just across the wrap from node 0 (-3.1): the shortest way round, not 6 rad back.
  PoseGraph2D graph;
  ASSERT_TRUE(graph.AddNode({0, Pose2(0, 0, 3.1), false}).ok());
  ASSERT_TRUE(graph.AddNode({1, Pose2(-0.9, 0.1, -3.1), false}).ok());
  ASSERT_TRUE(graph.AddEdge(Edge(0, 1, Pose2(1, 0, 0.2))).ok());
  ASSERT_TRUE(graph.Optimize().ok());
  const Pose2 expected = Pose2(0, 0, 3.1) * Pose2(1, 0, 0.2);
  EXPECT_TRUE(PoseNear(graph.NodePose(1), expected, 1e-9, 1e-9));
  EXPECT_NEAR(graph.NodePose(1).yaw, 3.3 - 2 * M_PI, 1e-9);

  // Two laps of a 24-node circle: the headings cross ±pi four times; the loop edge
  // 47 -> 0 sees a 2 pi - 1 step turn as one step.
  std::vector<Pose2> truth;
  for (int i = 0; i < 48; ++i) {
    const double a = 2 * M_PI * i / 24.0;
    truth.push_back(Pose2(3 * std::cos(a), 3 * std::sin(a), a + M_PI / 2));
  }
  const std::vector<Pose2> initial = NoisyOdometry(truth, 0.03, 0.05, 11);
  PoseGraph2D circle;
  for (int i = 0; i < 48; ++i) ASSERT_TRUE(circle.AddNode({i, initial[i], false}).ok());
  for (int i = 0; i < 47; ++i)
    ASSERT_TRUE(circle.AddEdge(Edge(i, i + 1, Between(truth[i], truth[i + 1]))).ok());
  for (int i = 0; i < 24; ++i)
    ASSERT_TRUE(
        circle.AddEdge(Edge(i, i + 24, Between(truth[i], truth[i + 24]), PoseGraphEdge::kLoop))
            .ok());
  ASSERT_TRUE(circle.AddEdge(Edge(47, 0, Between(truth[47], truth[0]), PoseGraphEdge::kLoop)).ok());
  ASSERT_TRUE(circle.Optimize().ok());
  for (int i = 0; i < 48; ++i) {
    EXPECT_TRUE(PoseNear(circle.NodePose(i), truth[i], 1e-6, 1e-6)) << i;
    EXPECT_LE(std::abs(circle.NodePose(i).yaw), M_PI);
  }
}

TEST(PoseGraph2DTest, FirstNodeStaysFixed) {
  const std::vector<Pose2> truth = SquareTruth();
  std::vector<Pose2> initial = NoisyOdometry(truth, 0.05, 0.03, 5);
  initial[0] = Pose2(5, -3, 2.5);  // inconsistent with every edge: only a fixed node stays
  PoseGraph2D graph;
  BuildSquare(truth, initial, &graph);
  EXPECT_TRUE(graph.IsNodeFixed(0));
  EXPECT_FALSE(graph.IsNodeFixed(1));
  ASSERT_TRUE(graph.Optimize().ok());
  const Pose2 first = graph.NodePose(0);
  EXPECT_EQ(first.x, 5.0);
  EXPECT_EQ(first.y, -3.0);
  EXPECT_EQ(first.yaw, 2.5);
  // The rest of the square is rebuilt around it.
  const Pose2 T_new_old = Pose2(5, -3, 2.5) * truth[0].Inverse();
  for (int i = 1; i < 40; ++i)
    EXPECT_TRUE(PoseNear(graph.NodePose(i), T_new_old * truth[i], 1e-6, 1e-6)) << i;

  // Without fix_first_node, a node marked fixed holds the gauge instead.
  PoseGraphOptions options;
  options.fix_first_node = false;
  PoseGraph2D other(options);
  for (int i = 0; i < 40; ++i) ASSERT_TRUE(other.AddNode({i, initial[i], i == 20}).ok());
  for (int i = 0; i < 39; ++i)
    ASSERT_TRUE(other.AddEdge(Edge(i, i + 1, Between(truth[i], truth[i + 1]))).ok());
  EXPECT_FALSE(other.IsNodeFixed(0));
  ASSERT_TRUE(other.Optimize().ok());
  EXPECT_EQ(other.NodePose(20).x, initial[20].x);
  EXPECT_EQ(other.NodePose(20).y, initial[20].y);
  EXPECT_EQ(other.NodePose(20).yaw, initial[20].yaw);
  EXPECT_GT((other.NodePose(0).translation() - initial[0].translation()).norm(), 0.1);
}

// The square with one wrong loop edge: node 30 claimed 3 m away from where it is seen
// from node 10, with the same confidence as the true edges.
int AddOutlier(const std::vector<Pose2>& truth, PoseGraph2D* graph) {
  int index = -1;
  EXPECT_TRUE(graph
                  ->AddEdge(Edge(10, 30, Between(truth[10], truth[30]) * Pose2(2.0, -2.2, 0.4),
                                 PoseGraphEdge::kLoop),
                            &index)
                  .ok());
  return index;
}

TEST(PoseGraph2DTest, RobustLossLimitsAnOutlierLoopEdge) {
  const std::vector<Pose2> truth = SquareTruth();
  const std::vector<Pose2> initial = NoisyOdometry(truth, 0.02, 0.01, 9);
  PoseGraphOptions plain_options;
  plain_options.loop_loss = PoseGraphOptions::Loss::kNone;
  PoseGraph2D plain(plain_options);
  BuildSquare(truth, initial, &plain);
  AddOutlier(truth, &plain);
  ASSERT_TRUE(plain.Optimize().ok());
  const double plain_error = MaxPositionError(plain, truth);

  // Cauchy's influence falls off with the residual, Huber's stays constant: measured, the
  // outlier moves the square 3.6 mm with Cauchy and 8.7 cm with Huber, against 1.02 m.
  const std::pair<PoseGraphOptions::Loss, double> kLossAndShare[] = {
      {PoseGraphOptions::Loss::kCauchy, 0.02}, {PoseGraphOptions::Loss::kHuber, 0.2}};
  for (const auto& [loss, share] : kLossAndShare) {
    PoseGraphOptions options;
    options.loop_loss = loss;
    PoseGraph2D robust(options);
    BuildSquare(truth, initial, &robust);
    const int outlier = AddOutlier(truth, &robust);
    ASSERT_TRUE(robust.Optimize().ok());
    const double robust_error = MaxPositionError(robust, truth);
    EXPECT_GT(plain_error, 0.5);
    EXPECT_LT(robust_error, share * plain_error) << "plain " << plain_error;

    // The outlier's residual gives it away; every true edge fits (chi-square, 3 dof).
    EXPECT_GT(robust.EdgeResidualChi2(outlier), 1000.0);
    for (int i = 0; i < robust.num_edges(); ++i)
      EXPECT_TRUE(i == outlier || robust.EdgeResidualChi2(i) < 7.81)
          << i << ": " << robust.EdgeResidualChi2(i);

    // Rejected, it no longer pulls: the exact edges give the truth back.
    robust.SetEdgeEnabled(outlier, false);
    EXPECT_FALSE(robust.edge_enabled(outlier));
    ASSERT_TRUE(robust.Optimize().ok());
    for (int i = 0; i < 40; ++i)
      EXPECT_TRUE(PoseNear(robust.NodePose(i), truth[i], 1e-6, 1e-6)) << i;
    EXPECT_GT(robust.EdgeResidualChi2(outlier), 1000.0);  // still evaluated when disabled
    robust.SetEdgeEnabled(outlier, true);
    EXPECT_TRUE(robust.edge_enabled(outlier));
    ASSERT_TRUE(robust.Optimize().ok());
    EXPECT_LT(MaxPositionError(robust, truth), share * plain_error);
  }
}

// The linear initial guess replaces the poses given only when it costs less, and only on
// the first call. Given the optimum itself of a square whose wrong loop edge (no robust
// loss) leaves metre residuals, far from linear, it costs more and is not taken.
TEST(PoseGraph2DTest, LinearInitialGuessIsKeptOnlyWhenItCostsLess) {
  const std::vector<Pose2> truth = SquareTruth();
  PoseGraphOptions options;
  options.loop_loss = PoseGraphOptions::Loss::kNone;
  options.linear_initial_guess_min_nodes = 0;
  PoseGraph2D from_odometry(options);
  BuildSquare(truth, NoisyOdometry(truth, 0.02, 0.01, 9), &from_odometry);
  AddOutlier(truth, &from_odometry);
  PoseGraphSummary summary;
  ASSERT_TRUE(from_odometry.Optimize(&summary).ok());
  EXPECT_TRUE(summary.linear_initial_guess);
  ASSERT_TRUE(from_odometry.Optimize(&summary).ok());
  EXPECT_FALSE(summary.linear_initial_guess);

  std::vector<Pose2> optimum;
  for (int i = 0; i < 40; ++i) optimum.push_back(from_odometry.NodePose(i));
  PoseGraph2D from_optimum(options);
  BuildSquare(truth, optimum, &from_optimum);
  AddOutlier(truth, &from_optimum);
  ASSERT_TRUE(from_optimum.Optimize(&summary).ok());
  EXPECT_FALSE(summary.linear_initial_guess);
  for (int i = 0; i < 40; ++i)
    EXPECT_TRUE(PoseNear(from_optimum.NodePose(i), optimum[i], 1e-6, 1e-6)) << i;
}

TEST(PoseGraph2DTest, RejectsBadInput) {
  PoseGraph2D graph;
  ASSERT_TRUE(graph.AddNode({0, Pose2(), false}).ok());
  ASSERT_TRUE(graph.AddNode({1, Pose2(1, 0, 0), false}).ok());
  const auto expect_error = [](const Status& status, const std::string& needle) {
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
    EXPECT_NE(status.message().find(needle), std::string::npos) << status.message();
  };
  expect_error(graph.AddNode({1, Pose2(), false}), "node 1: id already");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_error(graph.AddNode({2, Pose2(nan, 0, 0), false}), "not finite");

  expect_error(graph.AddEdge(Edge(0, 7, Pose2(1, 0, 0))), "edge 0 -> 7: names a node");
  expect_error(graph.AddEdge(Edge(1, 1, Pose2(1, 0, 0))), "itself");
  expect_error(graph.AddEdge(Edge(0, 1, Pose2(1, nan, 0))), "measurement is not finite");
  Eigen::Matrix3d information = kInformation;
  information(1, 1) = nan;
  expect_error(graph.AddEdge(Edge(0, 1, Pose2(1, 0, 0), PoseGraphEdge::kLoop, information)),
               "not finite");
  information = Eigen::Vector3d(100, -1, 100).asDiagonal();
  expect_error(graph.AddEdge(Edge(0, 1, Pose2(1, 0, 0), PoseGraphEdge::kLoop, information)),
               "not positive definite");
  information = Eigen::Vector3d(100, 0, 100).asDiagonal();  // semi-definite
  expect_error(graph.AddEdge(Edge(0, 1, Pose2(1, 0, 0), PoseGraphEdge::kLoop, information)),
               "not positive definite");
  information = Eigen::Matrix3d::Identity();
  information(0, 1) = 0.5;
  expect_error(graph.AddEdge(Edge(0, 1, Pose2(1, 0, 0), PoseGraphEdge::kLoop, information)),
               "not symmetric");
  EXPECT_EQ(graph.num_nodes(), 2);
  EXPECT_EQ(graph.num_edges(), 0);

  // Nothing to optimise is not an error.
  PoseGraphSummary summary;
  ASSERT_TRUE(graph.Optimize(&summary).ok());
  EXPECT_TRUE(summary.converged);
  EXPECT_EQ(summary.iterations, 0);
}

TEST(PoseGraph2DTest, OptimisationIsDeterministic) {
  testing::SimulatedPoseGraphOptions simulation;
  simulation.num_nodes = 1000;
  simulation.num_loop_edges = 3000;
  simulation.box_steps = 25;
  const testing::SimulatedPoseGraph simulated = testing::MakeSimulatedPoseGraph(simulation);
  PoseGraph2D first, second;
  ASSERT_TRUE(testing::AddSimulatedPoseGraph(simulated, 0, 1000, &first).ok());
  ASSERT_TRUE(testing::AddSimulatedPoseGraph(simulated, 0, 1000, &second).ok());
  PoseGraphSummary first_summary, second_summary;
  ASSERT_TRUE(first.Optimize(&first_summary).ok());
  ASSERT_TRUE(second.Optimize(&second_summary).ok());
  EXPECT_EQ(first_summary.iterations, second_summary.iterations);
  EXPECT_EQ(first_summary.final_cost, second_summary.final_cost);
  for (int i = 0; i < 1000; ++i) {
    const Pose2 a = first.NodePose(i), b = second.NodePose(i);
    ASSERT_TRUE(a.x == b.x && a.y == b.y && a.yaw == b.yaw) << i << ": " << a << " vs " << b;
  }
}

TEST(PoseGraph2DTest, G2oRoundTrip) {
  testing::SimulatedPoseGraphOptions simulation;
  simulation.num_nodes = 200;
  simulation.num_loop_edges = 400;
  simulation.box_steps = 11;
  const testing::SimulatedPoseGraph simulated = testing::MakeSimulatedPoseGraph(simulation);
  PoseGraph2D graph;
  ASSERT_TRUE(testing::AddSimulatedPoseGraph(simulated, 0, 200, &graph).ok());
  ASSERT_TRUE(graph.Optimize().ok());
  const int rejected = graph.num_edges() - 1;
  graph.SetEdgeEnabled(rejected, false);

  hslam::testing::TemporaryDirectory dir;
  ASSERT_TRUE(WriteG2o(dir.File("graph.g2o"), PoseGraphToG2o(graph)).ok());
  G2oGraph g2o;
  const Status read = ReadG2o(dir.File("graph.g2o"), &g2o);
  ASSERT_TRUE(read.ok()) << read.message();
  EXPECT_EQ(g2o.fixed, std::vector<int>{0});
  PoseGraph2D reloaded;
  const Status built = PoseGraphFromG2o(g2o, &reloaded);
  ASSERT_TRUE(built.ok()) << built.message();

  ASSERT_EQ(reloaded.num_nodes(), graph.num_nodes());
  ASSERT_EQ(reloaded.num_edges(), graph.num_edges() - 1);  // the rejected edge stays out
  for (int i = 0; i < 200; ++i) {
    EXPECT_TRUE(PoseNear(reloaded.NodePose(i), graph.NodePose(i), 1e-9, 1e-9)) << i;
    EXPECT_EQ(reloaded.IsNodeFixed(i), graph.IsNodeFixed(i)) << i;
  }
  for (int i = 0; i < reloaded.num_edges(); ++i) {
    const PoseGraphEdge& a = reloaded.edge(i);
    const PoseGraphEdge& b = graph.edge(i);
    EXPECT_EQ(a.from, b.from);
    EXPECT_EQ(a.to, b.to);
    EXPECT_EQ(a.kind, b.kind) << i;
    EXPECT_TRUE(PoseNear(a.T_from_to, b.T_from_to, 1e-9, 1e-9)) << i;
    EXPECT_TRUE(a.information.isApprox(b.information, 1e-9)) << i;
  }
  // Already optimal: optimising the reloaded graph hardly moves it.
  ASSERT_TRUE(graph.Optimize().ok());
  ASSERT_TRUE(reloaded.Optimize().ok());
  for (int i = 0; i < 200; ++i)
    EXPECT_TRUE(PoseNear(reloaded.NodePose(i), graph.NodePose(i), 1e-6, 1e-6)) << i;

  // A semi-definite information, which g2o files may hold, is refused by name.
  g2o.edges[3].information(2, 2) = 0.0;
  g2o.edges[3].information(0, 2) = g2o.edges[3].information(2, 0) = 0.0;
  g2o.edges[3].information(1, 2) = g2o.edges[3].information(2, 1) = 0.0;
  PoseGraph2D refused;
  const Status status = PoseGraphFromG2o(g2o, &refused);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("edge 3 -> 4: information matrix is not positive definite"),
            std::string::npos)
      << status.message();
}

TEST(PoseGraph2DTest, IncrementalOptimisationMatchesAFreshOne) {
  testing::SimulatedPoseGraphOptions simulation;
  simulation.num_nodes = 600;
  simulation.num_loop_edges = 1800;
  simulation.box_steps = 19;
  // Edges 1000x more accurate than their information says: the optimum keeps a small
  // residual, so the cost resolves the poses to rounding (see TightOptions), while leaving
  // out any edge would still move the optimum by ~1e-4 m. The initial guess is a poor
  // odometry (5 cm, 0.01 rad per step).
  simulation.noise_scale = 1e-3;
  testing::SimulatedPoseGraph simulated = testing::MakeSimulatedPoseGraph(simulation);
  simulated.initial = NoisyOdometry(simulated.truth, 0.05, 0.01, 13);

  PoseGraph2D incremental(TightOptions());
  ASSERT_TRUE(testing::AddSimulatedPoseGraph(simulated, 0, 300, &incremental).ok());
  ASSERT_TRUE(incremental.Optimize().ok());
  const int edges_before = incremental.num_edges();
  ASSERT_TRUE(testing::AddSimulatedPoseGraph(simulated, 300, 600, &incremental).ok());
  EXPECT_GT(incremental.num_edges(), edges_before);
  PoseGraphSummary summary;
  ASSERT_TRUE(incremental.Optimize(&summary).ok());

  PoseGraph2D fresh(TightOptions());
  ASSERT_TRUE(testing::AddSimulatedPoseGraph(simulated, 0, 600, &fresh).ok());
  PoseGraphSummary fresh_summary;
  ASSERT_TRUE(fresh.Optimize(&fresh_summary).ok());
  EXPECT_NEAR(summary.final_cost, fresh_summary.final_cost, 1e-9 * fresh_summary.final_cost);
  for (int i = 0; i < 600; ++i)
    ASSERT_TRUE(PoseNear(incremental.NodePose(i), fresh.NodePose(i), 1e-9, 1e-9)) << i;
}

// The data-set test (no standard 2D pose-graph data set is available offline): a 5000-node
// Manhattan walk with 15000 loop edges, optimised from its noisy odometry (through the
// linear initial guess), reaches the optimum it reaches from the ground truth, and that
// optimum is statistically right.
TEST(PoseGraph2DTest, SimulatedManhattanGraphFromOdometry) {
  const testing::SimulatedPoseGraph simulated =
      testing::MakeSimulatedPoseGraph(testing::SimulatedPoseGraphOptions());
  ASSERT_EQ(simulated.edges.size(), 4999u + 15000u);
  PoseGraph2D graph;
  ASSERT_TRUE(testing::AddSimulatedPoseGraph(simulated, 0, 5000, &graph).ok());
  PoseGraphSummary summary;
  ASSERT_TRUE(graph.Optimize(&summary).ok());
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_TRUE(summary.linear_initial_guess);

  // The reference starts from the truth itself, not from a linear guess.
  testing::SimulatedPoseGraph from_truth = simulated;
  from_truth.initial = simulated.truth;
  PoseGraphOptions from_truth_options;
  from_truth_options.linear_initial_guess_min_nodes = 5001;
  PoseGraph2D reference(from_truth_options);
  ASSERT_TRUE(testing::AddSimulatedPoseGraph(from_truth, 0, 5000, &reference).ok());
  ASSERT_TRUE(reference.Optimize().ok());

  double initial_error2 = 0.0, error2 = 0.0, chi2 = 0.0, max_dxy = 0.0, max_dyaw = 0.0;
  for (int i = 0; i < 5000; ++i) {
    const Pose2 d = Between(reference.NodePose(i), graph.NodePose(i));
    max_dxy = std::max(max_dxy, d.Norm());
    max_dyaw = std::max(max_dyaw, std::abs(d.yaw));
    initial_error2 +=
        (simulated.initial[i].translation() - simulated.truth[i].translation()).squaredNorm();
    error2 += (graph.NodePose(i).translation() - simulated.truth[i].translation()).squaredNorm();
  }
  EXPECT_LT(max_dxy, 5e-3);
  EXPECT_LT(max_dyaw, 5e-4);
  for (int i = 0; i < graph.num_edges(); ++i) chi2 += graph.EdgeResidualChi2(i);
  // The estimate is some 15x nearer the truth than dead reckoning, and the edges fit as
  // their noise says: chi-square per degree of freedom (3 per edge, less 3 per free node)
  // within 3 % of 1.
  EXPECT_LT(std::sqrt(error2 / 5000), std::sqrt(initial_error2 / 5000) / 15.0);
  const double dof = 3.0 * graph.num_edges() - 3.0 * (graph.num_nodes() - 1);
  EXPECT_NEAR(chi2 / dof, 1.0, 0.03);
}

}  // namespace
}  // namespace hslam::backend
