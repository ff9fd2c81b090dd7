// The full hybrid pipeline (default configuration, seed 1) on the shared benchmark logs:
// the relation metric over all relations must stay near today's numbers (README table),
// so a regression fails here. Deterministic for a toolchain: same seed, same numbers.
#include <gtest/gtest.h>

#include "apps/config.h"
#include "backend/hybrid_slam.h"
#include "core/carmen_reader.h"
#include "evaluation/relations.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

struct Bounds {
  const char* log;
  double all_max_m;    // all relations, translational mean
  double all_max_deg;  // all relations, rotational mean
};

class HybridAccuracyTest : public ::testing::TestWithParam<Bounds> {};

TEST_P(HybridAccuracyTest, RelationErrorStaysBounded) {
  const Bounds& bounds = GetParam();
  const std::string name = bounds.log;
  HSLAM_REQUIRE_DATA("radish/" + name + ".clf.bz2", log_path);
  HSLAM_REQUIRE_DATA("radish/" + name + ".relations", relations_path);
  SensorLog log;
  ASSERT_TRUE(ReadCarmenLog(log_path, {}, &log).ok());
  std::vector<evaluation::Relation> relations;
  ASSERT_TRUE(evaluation::ReadRelations(relations_path, &relations).ok());
  backend::HybridSlamRun run;
  ASSERT_TRUE(backend::RunHybridSlam(log, apps::HslamConfig{}.HybridOptions(), &run).ok());
  const auto result = evaluation::EvaluateRelations(run.trajectory, relations);
  const backend::BackEndStats& stats = run.back_end->stats();
  std::printf("%s: hybrid all %.4f m %.3f deg, local %.4f m (%d keyframes, %d loops)\n",
              name.c_str(), result.all.translation_m.mean, result.all.rotation_deg.mean,
              result.local.translation_m.mean, stats.keyframes,
              stats.loops_added - stats.loops_rejected);
  EXPECT_EQ(result.unmatched, 0);
  EXPECT_GT(stats.loops_added - stats.loops_rejected, 20);
  EXPECT_LT(result.all.translation_m.mean, bounds.all_max_m);
  EXPECT_LT(result.all.rotation_deg.mean, bounds.all_max_deg);
}

// Today: intel 0.0164 / 0.290, aces 0.0382 / 0.359, fr079 0.0348 / 0.479.
INSTANTIATE_TEST_SUITE_P(Radish, HybridAccuracyTest,
                         ::testing::Values(Bounds{"intel", 0.020, 0.35},
                                           Bounds{"aces", 0.045, 0.42},
                                           Bounds{"fr079", 0.040, 0.55}),
                         [](const auto& info) { return std::string(info.param.log); });

}  // namespace
}  // namespace hslam
