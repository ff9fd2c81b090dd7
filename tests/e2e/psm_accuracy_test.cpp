// PSM laser odometry on the shared benchmark logs must beat raw odometry on the relation
// metric, over all relations and over the local (<= 5 s) ones, and run through every log
// without odometry. The bounds sit a little above today's numbers (README table) so a
// regression fails here.
#include <gtest/gtest.h>

#include "core/carmen_reader.h"
#include "core/odometry_interpolation.h"
#include "evaluation/relations.h"
#include "frontend/laser_odometry.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

struct Bounds {
  const char* log;
  double local_max_m;        // PSM seeded by odometry, local mean
  double laser_local_max_m;  // --motion laser, local mean
};

class PsmAccuracyTest : public ::testing::TestWithParam<Bounds> {};

TEST_P(PsmAccuracyTest, BeatsRawOdometryOnTheRelationMetric) {
  const Bounds& bounds = GetParam();
  const std::string name = bounds.log;
  HSLAM_REQUIRE_DATA("radish/" + name + ".clf.bz2", log_path);
  HSLAM_REQUIRE_DATA("radish/" + name + ".relations", relations_path);
  SensorLog log;
  ASSERT_TRUE(ReadCarmenLog(log_path, {}, &log).ok());
  std::vector<evaluation::Relation> relations;
  ASSERT_TRUE(evaluation::ReadRelations(relations_path, &relations).ok());

  const auto odometry = evaluation::EvaluateRelations(OdometryAtScans(log), relations);
  frontend::LaserOdometryStats stats;
  frontend::LaserOdometryOptions options;
  const auto psm =
      evaluation::EvaluateRelations(frontend::RunLaserOdometry(log, options, &stats), relations);
  options.use_odometry = false;
  frontend::LaserOdometryStats laser_stats;
  const auto laser = evaluation::EvaluateRelations(
      frontend::RunLaserOdometry(log, options, &laser_stats), relations);
  std::printf(
      "%s: odometry all %.4f local %.4f | psm all %.4f local %.4f (%d failed) | "
      "laser all %.4f local %.4f (%d failed)\n",
      name.c_str(), odometry.all.translation_m.mean, odometry.local.translation_m.mean,
      psm.all.translation_m.mean, psm.local.translation_m.mean, stats.failed,
      laser.all.translation_m.mean, laser.local.translation_m.mean, laser_stats.failed);

  EXPECT_EQ(psm.unmatched, 0);
  EXPECT_LT(psm.all.translation_m.mean, odometry.all.translation_m.mean);
  EXPECT_LT(psm.all.rotation_deg.mean, odometry.all.rotation_deg.mean);
  EXPECT_LT(psm.local.translation_m.mean, odometry.local.translation_m.mean);
  EXPECT_LT(psm.local.rotation_deg.mean, odometry.local.rotation_deg.mean);
  EXPECT_LT(psm.local.translation_m.mean, bounds.local_max_m);
  // Without odometry: every scan gets a pose and the local error stays bounded.
  EXPECT_EQ(laser.unmatched, 0);
  EXPECT_LT(laser.local.translation_m.mean, bounds.laser_local_max_m);
  EXPECT_LT(laser_stats.failed, laser_stats.scans / 50);
}

INSTANTIATE_TEST_SUITE_P(Radish, PsmAccuracyTest,
                         ::testing::Values(Bounds{"intel", 0.0140, 0.040},
                                           Bounds{"aces", 0.0370, 0.075},
                                           Bounds{"fr079", 0.0330, 0.030}),
                         [](const auto& info) { return std::string(info.param.log); });

}  // namespace
}  // namespace hslam
