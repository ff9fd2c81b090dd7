// Each method (default configuration, seed 1) on the shared benchmark logs, by the relation
// metric: the bounds sit just above today's numbers (the README's tables, with the spread
// between CPUs with and without FMA), so a regression fails here. Deterministic for a
// toolchain: same seed, same numbers.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "apps/config.h"
#include "backend/hybrid_slam.h"
#include "core/carmen_reader.h"
#include "core/odometry_interpolation.h"
#include "evaluation/relations.h"
#include "frontend/fastslam.h"
#include "frontend/fastslam_runner.h"
#include "frontend/laser_odometry.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

// Upper bounds of a method on one log (relation errors: translational m, rotational deg).
struct Bounds {
  const char* log;
  double all_m;
  double all_deg;
  double local_m;  // the local (<= 5 s) relations
};

std::string LogName(const ::testing::TestParamInfo<Bounds>& info) { return info.param.log; }

// The log and its relations, read; the test is skipped (failed under CI) without them.
#define HSLAM_READ_RADISH(bounds, log, relations)                                             \
  HSLAM_REQUIRE_DATA(std::string("radish/") + (bounds).log + ".clf.bz2", log##_path);         \
  HSLAM_REQUIRE_DATA(std::string("radish/") + (bounds).log + ".relations", relations##_path); \
  SensorLog log;                                                                              \
  ASSERT_TRUE(ReadCarmenLog(log##_path, {}, &log).ok());                                      \
  std::vector<evaluation::Relation> relations;                                                \
  ASSERT_TRUE(evaluation::ReadRelations(relations##_path, &relations).ok())

using Result = evaluation::RelationMetricResult;

void Print(const char* method, const char* log, const Result& result) {
  std::printf("%s: %s all %.4f m %.3f deg, local %.4f m %.3f deg\n", log, method,
              result.all.translation_m.mean, result.all.rotation_deg.mean,
              result.local.translation_m.mean, result.local.rotation_deg.mean);
}

void ExpectWithin(const Result& result, const Bounds& bounds) {
  EXPECT_EQ(result.unmatched, 0);
  EXPECT_LT(result.all.translation_m.mean, bounds.all_m);
  EXPECT_LT(result.all.rotation_deg.mean, bounds.all_deg);
  EXPECT_LT(result.local.translation_m.mean, bounds.local_m);
}

// PSM laser odometry beats raw odometry over all and over the local relations; without
// odometry (--motion laser) every scan still gets a pose and the local error stays bounded.
struct PsmBounds {
  const char* log;
  double local_m;        // seeded by odometry, local relations
  double laser_local_m;  // --motion laser, local relations
};

class PsmAccuracyTest : public ::testing::TestWithParam<PsmBounds> {};

TEST_P(PsmAccuracyTest, BeatsRawOdometryOnTheRelationMetric) {
  const PsmBounds& bounds = GetParam();
  HSLAM_READ_RADISH(bounds, log, relations);
  const Result odometry = evaluation::EvaluateRelations(OdometryAtScans(log), relations);
  frontend::LaserOdometryOptions options;
  frontend::LaserOdometryStats stats;
  const Result psm =
      evaluation::EvaluateRelations(frontend::RunLaserOdometry(log, options, &stats), relations);
  options.use_odometry = false;
  frontend::LaserOdometryStats laser_stats;
  const Result laser = evaluation::EvaluateRelations(
      frontend::RunLaserOdometry(log, options, &laser_stats), relations);
  Print("odometry", bounds.log, odometry);
  Print("psm", bounds.log, psm);
  Print("psm, laser alone", bounds.log, laser);
  EXPECT_EQ(psm.unmatched, 0);
  EXPECT_LT(psm.all.translation_m.mean, odometry.all.translation_m.mean);
  EXPECT_LT(psm.all.rotation_deg.mean, odometry.all.rotation_deg.mean);
  EXPECT_LT(psm.local.translation_m.mean, odometry.local.translation_m.mean);
  EXPECT_LT(psm.local.rotation_deg.mean, odometry.local.rotation_deg.mean);
  EXPECT_LT(psm.local.translation_m.mean, bounds.local_m);
  EXPECT_EQ(laser.unmatched, 0);
  EXPECT_LT(laser.local.translation_m.mean, bounds.laser_local_m);
  EXPECT_LT(laser_stats.failed, laser_stats.scans / 50);
}

INSTANTIATE_TEST_SUITE_P(Radish, PsmAccuracyTest,
                         ::testing::Values(PsmBounds{"intel", 0.0140, 0.040},
                                           PsmBounds{"aces", 0.0370, 0.075},
                                           PsmBounds{"fr079", 0.0330, 0.030}),
                         [](const auto& info) { return std::string(info.param.log); });

class FrontendAccuracyTest : public ::testing::TestWithParam<Bounds> {};

TEST_P(FrontendAccuracyTest, RelationErrorStaysBounded) {
  const Bounds& bounds = GetParam();
  HSLAM_READ_RADISH(bounds, log, relations);
  frontend::FastSlam filter(frontend::FastSlamOptions{});
  ASSERT_TRUE(frontend::RunFastSlam(log, frontend::LaserOdometryOptions{}, &filter).ok());
  const Result result = evaluation::EvaluateRelations(filter.BestTrajectory(), relations);
  Print("frontend", bounds.log, result);
  ExpectWithin(result, bounds);
}

// Today, all m / deg, local m: intel 0.0376 / 0.416, 0.0189; aces 0.0427 / 0.435, 0.0394;
// fr079 0.0347 / 0.527, 0.0274.
INSTANTIATE_TEST_SUITE_P(Radish, FrontendAccuracyTest,
                         ::testing::Values(Bounds{"intel", 0.045, 0.50, 0.023},
                                           Bounds{"aces", 0.050, 0.52, 0.045},
                                           Bounds{"fr079", 0.042, 0.63, 0.032}),
                         LogName);

// The hybrid also closes loops: more than 20 kept on each log.
class HybridAccuracyTest : public ::testing::TestWithParam<Bounds> {};

TEST_P(HybridAccuracyTest, RelationErrorStaysBounded) {
  const Bounds& bounds = GetParam();
  HSLAM_READ_RADISH(bounds, log, relations);
  backend::HybridSlamRun run;
  ASSERT_TRUE(backend::RunHybridSlam(log, apps::HslamConfig{}.HybridOptions(), &run).ok());
  const Result result = evaluation::EvaluateRelations(run.trajectory, relations);
  Print("hybrid", bounds.log, result);
  const backend::BackEndStats& stats = run.back_end->stats();
  EXPECT_GT(stats.loops_added - stats.loops_rejected, 20);
  ExpectWithin(result, bounds);
}

// Today (README, with FMA / without): intel 0.0147 / 0.0153 m, 0.220 / 0.223 deg; aces
// 0.0362 / 0.0363, 0.321 / 0.317; fr079 0.0309 / 0.0304, 0.447 / 0.442; local (with FMA)
// 0.0121, 0.0345, 0.0240 m. The bounds are the targets (aces: level with Cartographer) or
// a little above.
INSTANTIATE_TEST_SUITE_P(Radish, HybridAccuracyTest,
                         ::testing::Values(Bounds{"intel", 0.0165, 0.25, 0.0140},
                                           Bounds{"aces", 0.0375, 0.35, 0.0360},
                                           Bounds{"fr079", 0.0330, 0.47, 0.0260}),
                         LogName);

}  // namespace
}  // namespace hslam
