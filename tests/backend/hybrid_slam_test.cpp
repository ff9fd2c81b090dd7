// The hybrid pipeline on the simulated office (+10 % left-wheel error): loops are closed,
// the result stays near the truth, the same seed gives the same output, and scans between
// keyframes follow their keyframes' corrections.
#include "backend/hybrid_slam.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/builtin_worlds.h"
#include "core/odometry_interpolation.h"
#include "core/simulator.h"
#include "evaluation/trajectory_metrics.h"
#include "tests/backend/simulated_keyframes.h"

namespace hslam::backend {
namespace {

const SimulationResult& Office() {
  static const SimulationResult* const result = [] {
    auto* sim = new SimulationResult;
    BuiltinWorld world;
    EXPECT_TRUE(MakeBuiltinWorld("office", &world).ok());
    SimulatorOptions options;
    options.seed = 1;
    EXPECT_TRUE(Simulate(world, options, sim).ok());
    return sim;
  }();
  return *result;
}

HybridSlamOptions Options() {
  HybridSlamOptions options;
  options.filter.particles.count = 30;
  return options;
}

TEST(HybridSlamTest, ClosesLoopsAndStaysNearTheTruth) {
  const SimulationResult& sim = Office();
  HybridSlamRun run;
  ASSERT_TRUE(RunHybridSlam(sim.log, Options(), &run).ok());
  ASSERT_EQ(run.trajectory.size(), sim.groundtruth.size());
  const BackEndStats& stats = run.back_end->stats();
  EXPECT_GT(stats.keyframes, 100);
  EXPECT_GT(stats.loops_added - stats.loops_rejected, 10);
  EXPECT_GT(stats.optimizations, 0);
  // Keyframes: a node each, a sequential edge between neighbours, plus the loop edges.
  EXPECT_EQ(run.back_end->graph().num_nodes(), stats.keyframes);
  EXPECT_EQ(run.back_end->graph().num_edges(), stats.keyframes - 1 + stats.loops_added);
  const double ate = evaluation::ComputeAte(run.trajectory, sim.groundtruth).position_error_m.rmse;
  const double odometry_ate =
      evaluation::ComputeAte(OdometryAtScans(sim.log), sim.groundtruth).position_error_m.rmse;
  std::printf("office hybrid: ATE %.4f m (odometry %.3f m), %d keyframes, %d loops\n", ate,
              odometry_ate, stats.keyframes, stats.loops_added - stats.loops_rejected);
  EXPECT_GT(odometry_ate, 2.0);
  EXPECT_LT(ate, 0.15);
}

// IMU + laser only (no wheel odometry), the IMU's velocities in the velocity motion model:
// the back end's corrections must not corrupt the filter's speed, which is fed back to the
// IMU integrator (a re-anchoring counted as motion: ATE 1.6 m), nor may the IMU's dead
// reckoning give the sequential edges (0.17 m).
TEST(HybridSlamTest, ImuVelocityModeStaysNearTheTruth) {
  BuiltinWorld world;
  ASSERT_TRUE(MakeBuiltinWorld("office", &world).ok());
  SimulatorOptions simulator;
  simulator.seed = 1;
  simulator.imu = true;
  SimulationResult sim;
  ASSERT_TRUE(Simulate(world, simulator, &sim).ok());
  HybridSlamOptions options;  // the defaults: with 30 particles 0.16 m
  options.filter.motion = frontend::MotionSource::kImuVelocity;
  HybridSlamRun run;
  ASSERT_TRUE(RunHybridSlam(sim.log, options, &run).ok());
  ASSERT_EQ(run.trajectory.size(), sim.groundtruth.size());
  const double ate = evaluation::ComputeAte(run.trajectory, sim.groundtruth).position_error_m.mean;
  std::printf("office hybrid, imu-velocity: ATE mean %.4f m, %d re-anchorings\n", ate,
              run.reanchors);
  EXPECT_GT(run.reanchors, 0);
  EXPECT_LT(ate, 0.15);  // SPEC §5: IMU-only modes <= 0.15 m on office
}

// The corridor loop's lap ends where it began, in a corridor whose walls fit the lap's end
// wherever along them: the loop closes across the corridor and in heading (corridor
// closures), and the lap's drift goes. On seed 5 only the last scan closes it: the
// keyframe before it, half a metre short of the start, sees the start from behind.
TEST(HybridSlamTest, ClosesTheCorridorLoopAtItsStart) {
  static const SimulationResult* const sim = SimulateDrive("corridor-loop", 5);
  const auto run = [&](bool final_keyframe, HybridSlamRun* result) {
    HybridSlamOptions options;
    options.final_keyframe = final_keyframe;
    ASSERT_TRUE(RunHybridSlam(sim->log, options, result).ok());
    ASSERT_EQ(result->trajectory.size(), sim->groundtruth.size());
  };
  HybridSlamRun with, without;
  run(true, &with);
  run(false, &without);
  const BackEndStats& stats = with.back_end->stats();
  const int loops = stats.loops_added - stats.loops_rejected;
  const int loops_without =
      without.back_end->stats().loops_added - without.back_end->stats().loops_rejected;
  EXPECT_EQ(with.back_end->keyframes().size(), without.back_end->keyframes().size() + 1);
  EXPECT_GE(loops, 1);
  EXPECT_EQ(stats.search.corridor, stats.search.found);
  EXPECT_LT(loops_without, loops);
  const double ate =
      evaluation::ComputeAte(with.trajectory, sim->groundtruth).position_error_m.rmse;
  const double ate_without =
      evaluation::ComputeAte(without.trajectory, sim->groundtruth).position_error_m.rmse;
  std::printf("corridor loop hybrid: ATE %.4f m, %d loops (without the last scan: %.4f m, %d)\n",
              ate, loops, ate_without, loops_without);
  // 0.042 m when the sequential edges followed the PSM track; with the local matches the
  // lap's length along its corridors is 0.3 m off at its end (corridor closures say nothing
  // along them): 0.140 m.
  EXPECT_LT(ate, 0.15);
}

TEST(HybridSlamTest, SameSeedSameTrajectory) {
  const SimulationResult& sim = Office();
  HybridSlamRun a, b;
  ASSERT_TRUE(RunHybridSlam(sim.log, Options(), &a).ok());
  ASSERT_TRUE(RunHybridSlam(sim.log, Options(), &b).ok());
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    ASSERT_EQ(a.trajectory[i].pose.x, b.trajectory[i].pose.x) << i;
    ASSERT_EQ(a.trajectory[i].pose.y, b.trajectory[i].pose.y) << i;
    ASSERT_EQ(a.trajectory[i].pose.yaw, b.trajectory[i].pose.yaw) << i;
  }
}

TEST(HybridSlamTest, RefusesALogWithoutWhatTheMotionNeeds) {
  SensorLog log = Office().log;
  log.odometry.clear();
  log.BuildEventStream();
  HybridSlamRun run;
  EXPECT_EQ(RunHybridSlam(log, Options(), &run).code(), Status::Code::kInvalidInput);
}

TEST(PlaceScansTest, ScansFollowTheCorrectionsOfTheirKeyframes) {
  const auto scan = std::make_shared<const LaserScan>();
  std::vector<Keyframe> keyframes(2);
  keyframes[0] = {0, 0, 0.0, scan, 0.0};
  keyframes[1] = {1, 2, 2.0, scan, 1.0};
  // The front end: keyframe 1 one metre ahead of keyframe 0; the graph moved keyframe 1
  // up by 0.2 m.
  const std::vector<Pose2> motions = {Pose2(), Pose2(1.0, 0.0, 0.0)};
  const std::vector<Pose2> poses = {Pose2(), Pose2(1.0, 0.2, 0.0)};
  const std::vector<double> times = {0.0, 1.0, 2.0, 3.0};
  const std::vector<int> keyframe_of_scan = {0, 0, 1, 1};
  const std::vector<Pose2> relative = {Pose2(), Pose2(0.5, 0.0, 0.0), Pose2(),
                                       Pose2(0.5, 0.0, 0.0)};
  const Trajectory placed =
      PlaceScans(keyframes, poses, motions, times, keyframe_of_scan, relative);
  ASSERT_EQ(placed.size(), 4u);
  EXPECT_NEAR(placed[0].pose.y, 0.0, 1e-12);
  // Halfway between the keyframes in time: half of keyframe 1's correction.
  EXPECT_NEAR(placed[1].pose.x, 0.5, 1e-12);
  EXPECT_NEAR(placed[1].pose.y, 0.1, 1e-12);
  EXPECT_NEAR(placed[2].pose.y, 0.2, 1e-12);
  // After the last keyframe: rigidly with it.
  EXPECT_NEAR(placed[3].pose.x, 1.5, 1e-12);
  EXPECT_NEAR(placed[3].pose.y, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(placed[3].time_s, 3.0);
}

// Cell-for-cell equality of two grids over the union of their known cells.
bool SameGrid(const mapping::OccupancyGrid& a, const mapping::OccupancyGrid& b) {
  if (!a.KnownBounds() || !b.KnownBounds()) return !a.KnownBounds() && !b.KnownBounds();
  const mapping::CellBox& ba = *a.KnownBounds();
  const mapping::CellBox& bb = *b.KnownBounds();
  for (int y = std::min(ba.min.y, bb.min.y); y <= std::max(ba.max.y, bb.max.y); ++y)
    for (int x = std::min(ba.min.x, bb.min.x); x <= std::max(ba.max.x, bb.max.x); ++x)
      if (a.ValueAt({x, y}) != b.ValueAt({x, y})) return false;
  return true;
}

TEST(BuildKeyframeMapTest, ADrivenAgainPlaceCostsNoMoreKeyframes) {
  std::vector<Keyframe> once;
  std::vector<Pose2> poses;
  OfficeKeyframes(&once, &poses);
  once.resize(60);
  poses.resize(60);
  // The same stretch driven twice: with cells, the second drive's keyframes replace the
  // first's, so the map is the one of a single drive; without, every scan counts twice.
  std::vector<Keyframe> twice = once;
  twice.insert(twice.end(), once.begin(), once.end());
  std::vector<Pose2> twice_poses = poses;
  twice_poses.insert(twice_poses.end(), poses.begin(), poses.end());
  const mapping::OccupancyGridOptions grid;
  const Eigen::Vector2d center = poses.back().translation();
  EXPECT_TRUE(SameGrid(BuildKeyframeMap(twice, twice_poses, grid, center, 40.0, 1.0),
                       BuildKeyframeMap(once, poses, grid, center, 40.0, 1.0)));
  EXPECT_FALSE(SameGrid(BuildKeyframeMap(twice, twice_poses, grid, center, 40.0, 0.0),
                        BuildKeyframeMap(once, poses, grid, center, 40.0, 0.0)));
  // Cells thin out keyframes 0.5 m apart, but not all of them; a radius drops far ones.
  EXPECT_FALSE(SameGrid(BuildKeyframeMap(once, poses, grid, center, 40.0, 1.0),
                        BuildKeyframeMap(once, poses, grid, center, 40.0, 0.0)));
  EXPECT_FALSE(SameGrid(BuildKeyframeMap(once, poses, grid, center, 1.0, 0.0),
                        BuildKeyframeMap(once, poses, grid, center, 40.0, 0.0)));
  EXPECT_TRUE(BuildKeyframeMap(once, poses, grid, center, 1.0, 1.0).KnownBounds().has_value());
}

TEST(HybridSlamOptionsTest, InvalidOptionsNameTheSection) {
  HybridSlamOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.back_end.keyframe_distance_m = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("backend"), std::string::npos) << why;
  options = HybridSlamOptions();
  options.back_end.loop.min_inlier_fraction = 1.5;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("min_inlier_fraction"), std::string::npos) << why;
  options = HybridSlamOptions();
  options.feedback_map_cell_m = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("map cell"), std::string::npos) << why;
}

}  // namespace
}  // namespace hslam::backend

namespace hslam::backend {
namespace {

// The streaming API, message by message as a robot gives them: the same trajectory as the
// log replay, and each scan's pose as estimated when it came near the truth (the front
// end's, corrected by every loop closed so far). Scans without an odometry pose of their
// own get the odometry readings interpolated at their time.
TEST(HybridSlamStreamTest, MessageByMessageMatchesTheReplayAndTracksOnLine) {
  const SimulationResult& sim = Office();
  HybridSlamRun replay;
  ASSERT_TRUE(RunHybridSlam(sim.log, Options(), &replay).ok());

  HybridSlam slam(Options());
  std::vector<const LaserScan*> scans;
  double worst_online_m = 0.0;
  for (const SensorLog::Event& event : sim.log.events) {
    if (event.kind == SensorLog::Kind::kOdometry) slam.AddOdometry(sim.log.odometry[event.index]);
    if (event.kind != SensorLog::Kind::kLaser) continue;
    const LaserScan& scan = sim.log.scans[event.index];
    Pose2 now;
    ASSERT_TRUE(slam.AddScan(scan, &now).ok());
    const Pose2& truth = sim.groundtruth[scans.size()].pose;
    worst_online_m = std::max(worst_online_m, (now.translation() - truth.translation()).norm());
    scans.push_back(&scan);
  }
  ASSERT_TRUE(slam.Finish(ScanListSource(scans)).ok());
  const Trajectory& streamed = slam.run().trajectory;
  ASSERT_EQ(streamed.size(), replay.trajectory.size());
  for (std::size_t i = 0; i < streamed.size(); ++i) {
    EXPECT_EQ(streamed[i].pose.x, replay.trajectory[i].pose.x) << i;
    EXPECT_EQ(streamed[i].pose.yaw, replay.trajectory[i].pose.yaw) << i;
  }
  // The simulated start is the world origin; the on-line estimate never strays far.
  std::printf("office streamed: worst on-line position error %.3f m\n", worst_online_m);
  EXPECT_LT(worst_online_m, 0.4);

  // Without the scans' own odometry poses, the interpolated readings place the run alike.
  SensorLog stripped = sim.log;
  for (LaserScan& scan : stripped.scans) scan.odom_pose.reset();
  HybridSlamRun interpolated;
  ASSERT_TRUE(RunHybridSlam(stripped, Options(), &interpolated).ok());
  const double ate =
      evaluation::ComputeAte(interpolated.trajectory, sim.groundtruth).position_error_m.rmse;
  std::printf("office, odometry interpolated at the scans: ATE %.4f m (%zu readings)\n", ate,
              stripped.odometry.size());
  EXPECT_LT(ate, 0.15);
}

}  // namespace
}  // namespace hslam::backend
