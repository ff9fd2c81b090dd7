// The building suite (../shared/data/buildings) with the default configuration: a fast
// subset, each run's ATE against its ground truth under a bound a regression would break,
// and the hybrid no worse than its own filter. bench/building_suite_benchmark.sh runs the
// whole suite.
#include <gtest/gtest.h>

#include "apps/config.h"
#include "backend/hybrid_slam.h"
#include "core/carmen_reader.h"
#include "core/trajectory_io.h"
#include "evaluation/trajectory_metrics.h"
#include "frontend/fastslam_runner.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

struct Bounds {
  const char* run;
  double max_ate_m;  // hybrid ATE rmse
};

class BuildingSuiteAccuracyTest : public ::testing::TestWithParam<Bounds> {};

TEST_P(BuildingSuiteAccuracyTest, HybridStaysNearTheGroundTruth) {
  const Bounds& bounds = GetParam();
  const std::string name = bounds.run;
  HSLAM_REQUIRE_DATA("buildings/" + name + ".clf.bz2", log_path);
  HSLAM_REQUIRE_DATA("buildings/" + name + ".groundtruth.tum", truth_path);
  SensorLog log;
  ASSERT_TRUE(ReadCarmenLog(log_path, {}, &log).ok());
  Trajectory truth;
  ASSERT_TRUE(ReadTumTrajectory(truth_path, &truth).ok());
  const apps::HslamConfig config;
  backend::HybridSlamRun run;
  ASSERT_TRUE(backend::RunHybridSlam(log, config.HybridOptions(), &run).ok());
  const double hybrid = evaluation::ComputeAte(run.trajectory, truth).position_error_m.rmse;
  // The filter alone, as `hslam map --method frontend` runs it.
  frontend::FastSlam filter(config.HybridOptions().filter);
  ASSERT_TRUE(frontend::RunFastSlam(log, config.HybridOptions().laser_odometry, &filter).ok());
  const double alone = evaluation::ComputeAte(filter.BestTrajectory(), truth).position_error_m.rmse;
  const backend::BackEndStats& stats = run.back_end->stats();
  std::printf("%s: hybrid ATE %.3f m (filter alone %.3f m), %d loops (%d from the drift search)\n",
              name.c_str(), hybrid, alone, stats.loops_added - stats.loops_rejected,
              stats.loops_drift);
  EXPECT_LT(hybrid, bounds.max_ate_m);
  // Never worse than its own filter, within 10 % or 5 cm.
  EXPECT_LT(hybrid, std::max(1.1 * alone, alone + 0.05));
}

// Today (hybrid, filter alone): freiburg-101-moderate 0.045 / 0.067, orebro-moderate 0.145 /
// 0.366, fhw-moderate 0.147 / 2.75, belgioioso-moderate 0.101 / 0.663 m.
INSTANTIATE_TEST_SUITE_P(Buildings, BuildingSuiteAccuracyTest,
                         ::testing::Values(Bounds{"freiburg-101-moderate", 0.07},
                                           Bounds{"orebro-moderate", 0.25},
                                           Bounds{"fhw-moderate", 0.25},
                                           Bounds{"belgioioso-moderate", 0.25}),
                         [](const auto& info) {
                           std::string name = info.param.run;
                           for (char& c : name) c = c == '-' ? '_' : c;
                           return name;
                         });

}  // namespace
}  // namespace hslam
