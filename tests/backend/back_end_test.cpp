// The back end over the office drive's keyframes, their sequential measurements biased
// (1 % long, 0.05 degrees a keyframe to the left: 13 degrees over the drive) as a drifting
// front end's are: it must keep only loop closures that are right within their covariance
// (the look-alike rooms and the corridor offer wrong ones) and pull the keyframes back
// towards the truth.
#include "backend/back_end.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/backend/simulated_keyframes.h"

namespace hslam::backend {
namespace {

constexpr double kDegree = M_PI / 180.0;

struct Drive {
  std::vector<Keyframe> keyframes;
  std::vector<Pose2> truth;
  std::vector<Pose2> measured;  // measured[i]: motion from keyframe i-1 to i
};

Drive BiasedDrive() {
  Drive drive;
  OfficeKeyframes(&drive.keyframes, &drive.truth);
  drive.measured.push_back(drive.truth[0]);
  for (std::size_t i = 1; i < drive.truth.size(); ++i) {
    const Pose2 motion = drive.truth[i - 1].Inverse() * drive.truth[i];
    drive.measured.push_back(Pose2(1.01 * motion.x, 1.01 * motion.y, motion.yaw + 0.05 * kDegree));
  }
  return drive;
}

double MeanError(const std::vector<Pose2>& poses, const std::vector<Pose2>& truth) {
  double sum = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i)
    sum += (poses[i].translation() - truth[i].translation()).norm();
  return sum / poses.size();
}

TEST(BackEndTest, KeepsOnlyRightLoopsAndRemovesTheDrift) {
  const Drive drive = BiasedDrive();
  BackEnd back_end{BackEndOptions{}};
  std::vector<Pose2> dead_reckoning;
  for (std::size_t i = 0; i < drive.keyframes.size(); ++i) {
    dead_reckoning.push_back(i == 0 ? drive.measured[0]
                                    : dead_reckoning.back() * drive.measured[i]);
    BackEnd::Update update;
    ASSERT_TRUE(back_end
                    .AddKeyframe(*drive.keyframes[i].scan, drive.keyframes[i].scan_index,
                                 drive.measured[i], &update)
                    .ok());
    EXPECT_EQ(back_end.keyframes().size(), i + 1);
  }
  ASSERT_TRUE(back_end.Finish().ok());
  const BackEndStats& stats = back_end.stats();
  const PoseGraph2D& graph = back_end.graph();
  // Each loop edge against the truth, in its own covariance: honest edges give a chi-square
  // of 3 degrees of freedom (mean 3); a look-alike room or a slid corridor match, metres
  // off, hundreds.
  int enabled_loops = 0;
  double chi2_sum = 0.0;
  for (int index = 0; index < graph.num_edges(); ++index) {
    const PoseGraphEdge& edge = graph.edge(index);
    if (edge.kind != PoseGraphEdge::kLoop || !graph.edge_enabled(index)) continue;
    ++enabled_loops;
    const Pose2 error =
        (drive.truth[edge.from].Inverse() * drive.truth[edge.to]).Inverse() * edge.T_from_to;
    const Eigen::Vector3d v(error.x, error.y, error.yaw);
    const double chi2 = v.dot(edge.information * v);
    chi2_sum += chi2;
    EXPECT_LT(chi2, 16.3) << "loop " << edge.from << " -> " << edge.to << " off by " << error.Norm()
                          << " m, " << error.yaw / kDegree << " deg";
  }
  const double drifted = MeanError(dead_reckoning, drive.truth);
  const double corrected = MeanError(back_end.poses(), drive.truth);
  std::printf(
      "%d keyframes, %lld verified, %d inconsistent, %d in the graph (mean chi2 %.2f), "
      "%d rejected; mean error %.3f m -> %.3f m\n",
      stats.keyframes, static_cast<long long>(stats.search.found), stats.loops_inconsistent,
      enabled_loops, chi2_sum / enabled_loops, stats.loops_rejected, drifted, corrected);
  EXPECT_GT(enabled_loops, 15);
  EXPECT_LT(chi2_sum / enabled_loops, 4.0);
  EXPECT_GT(drifted, 0.8);
  EXPECT_LT(corrected, 0.35);
  EXPECT_GT(stats.optimizations, 0);
}

// Runs the biased drive; returns the keyframe ids after which AddKeyframe optimised.
std::vector<int> RunDrive(const BackEndOptions& options, BackEnd* back_end) {
  const Drive drive = BiasedDrive();
  std::vector<int> optimized_at;
  for (std::size_t i = 0; i < drive.keyframes.size(); ++i) {
    BackEnd::Update update;
    EXPECT_TRUE(back_end
                    ->AddKeyframe(*drive.keyframes[i].scan, drive.keyframes[i].scan_index,
                                  drive.measured[i], &update)
                    .ok());
    if (update.optimized) optimized_at.push_back(static_cast<int>(i));
  }
  EXPECT_TRUE(back_end->Finish().ok());
  EXPECT_LT(MeanError(back_end->poses(), drive.truth), 0.35) << options.optimize_spacing;
  std::printf("spacing %.2f: %d loops (%d from the drift search), mean error %.3f m\n",
              options.optimize_spacing, back_end->stats().loops_added,
              back_end->stats().loops_drift, MeanError(back_end->poses(), drive.truth));
  return optimized_at;
}

TEST(BackEndTest, OptimisationsAreSpacedInProportionToTheGraph) {
  BackEndOptions spaced;
  spaced.optimize_spacing = 0.2;
  BackEnd a(spaced);
  const std::vector<int> at = RunDrive(spaced, &a);
  ASSERT_GE(at.size(), 2u);
  for (std::size_t i = 1; i < at.size(); ++i)
    EXPECT_GE(at[i] - at[i - 1], 0.2 * (at[i] + 1)) << at[i - 1] << " then " << at[i];
  BackEndOptions unspaced;
  unspaced.optimize_spacing = 0.0;
  BackEnd b(unspaced);
  EXPECT_GT(RunDrive(unspaced, &b).size(), at.size());
}

TEST(BackEndTest, SearchesEveryOtherKeyframeRightAfterAClosure) {
  BackEndOptions sparse;
  BackEnd a(sparse);
  RunDrive(sparse, &a);
  BackEndOptions dense;
  dense.loop.sparse_search_every = 1;
  BackEnd b(dense);
  RunDrive(dense, &b);
  EXPECT_GT(a.stats().loops_added, 15);
  EXPECT_LT(a.stats().search.candidates, 0.85 * b.stats().search.candidates);
}

TEST(BackEndTest, ReplayedEdgesMustJoinConsecutiveKeyframes) {
  const Drive drive = BiasedDrive();
  BackEnd back_end{BackEndOptions{}};
  ASSERT_TRUE(
      back_end.AddKeyframeWithEdge(*drive.keyframes[0].scan, 0, drive.truth[0], nullptr).ok());
  // A second keyframe without its edge, or with an edge to the wrong nodes, is refused.
  EXPECT_FALSE(
      back_end.AddKeyframeWithEdge(*drive.keyframes[1].scan, 1, drive.truth[1], nullptr).ok());
  PoseGraphEdge edge;
  edge.from = 0;
  edge.to = 2;
  EXPECT_FALSE(
      back_end.AddKeyframeWithEdge(*drive.keyframes[1].scan, 1, drive.truth[1], &edge).ok());
  edge.to = 1;
  edge.T_from_to = drive.measured[1];
  EXPECT_TRUE(
      back_end.AddKeyframeWithEdge(*drive.keyframes[1].scan, 1, drive.truth[1], &edge).ok());
  EXPECT_EQ(back_end.graph().num_edges(), 1);
}

TEST(BackEndOptionsTest, InvalidOptionsNameTheField) {
  BackEndOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.consistency_rad = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("consistency"), std::string::npos) << why;
  options = BackEndOptions();
  options.loop.max_candidates = -1;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("loop: max_candidates"), std::string::npos) << why;
  options = BackEndOptions();
  options.optimize_spacing = 1.5;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("optimize_spacing"), std::string::npos) << why;
  options = BackEndOptions();
  options.loop.sparse_search_every = 0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("sparse_search_every"), std::string::npos) << why;
}

}  // namespace
}  // namespace hslam::backend
