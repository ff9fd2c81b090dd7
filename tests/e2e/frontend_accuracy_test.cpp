// The FastSLAM front end (default options, seed 1) on the shared benchmark logs: the
// relation metric over all relations must stay near today's numbers (README table), so
// a regression fails here. Deterministic for a toolchain: same seed, same numbers.
#include <gtest/gtest.h>

#include "core/carmen_reader.h"
#include "evaluation/relations.h"
#include "frontend/fastslam.h"
#include "frontend/fastslam_runner.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

struct Bounds {
  const char* log;
  double all_max_m;    // all relations, translational mean
  double all_max_deg;  // all relations, rotational mean
};

class FrontendAccuracyTest : public ::testing::TestWithParam<Bounds> {};

TEST_P(FrontendAccuracyTest, RelationErrorStaysBounded) {
  const Bounds& bounds = GetParam();
  const std::string name = bounds.log;
  HSLAM_REQUIRE_DATA("radish/" + name + ".clf.bz2", log_path);
  HSLAM_REQUIRE_DATA("radish/" + name + ".relations", relations_path);
  SensorLog log;
  ASSERT_TRUE(ReadCarmenLog(log_path, {}, &log).ok());
  std::vector<evaluation::Relation> relations;
  ASSERT_TRUE(evaluation::ReadRelations(relations_path, &relations).ok());
  frontend::FastSlam filter(frontend::FastSlamOptions{});
  ASSERT_TRUE(frontend::RunFastSlam(log, frontend::LaserOdometryOptions{}, &filter).ok());
  const auto result = evaluation::EvaluateRelations(filter.BestTrajectory(), relations);
  std::printf("%s: frontend all %.4f m %.3f deg, local %.4f m (%d updates, %d resamplings)\n",
              name.c_str(), result.all.translation_m.mean, result.all.rotation_deg.mean,
              result.local.translation_m.mean, filter.stats().updates, filter.stats().resamplings);
  EXPECT_EQ(result.unmatched, 0);
  EXPECT_LT(result.all.translation_m.mean, bounds.all_max_m);
  EXPECT_LT(result.all.rotation_deg.mean, bounds.all_max_deg);
}

INSTANTIATE_TEST_SUITE_P(Radish, FrontendAccuracyTest,
                         ::testing::Values(Bounds{"intel", 0.050, 0.60},
                                           Bounds{"aces", 0.060, 0.60},
                                           Bounds{"fr079", 0.050, 0.70}),
                         [](const auto& info) { return std::string(info.param.log); });

}  // namespace
}  // namespace hslam
