// Pins the relation metric to its published definition: raw odometry on the three Freiburg
// benchmark logs must score the published raw-odometry errors quoted in the radish README and the
// shared data's README: intel 7.37 m / 39.2°, aces 0.55 m / 2.33°, fr079 6.51 m / 30.3°.
//
// The trajectory is OdometryAtScans, i.e. what `hslam map --method odometry` writes: the
// odometry pose each FLASER line carries. Only that pose reproduces all of them within 1 %:
// ODOM interpolated at the scan times gives 2.215° instead of 2.33° on ACES (−4.9 %), where
// the logged pose is the last ODOM reading, on average 0.117 s older than the scan.

#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "core/carmen_reader.h"
#include "core/odometry_interpolation.h"
#include "evaluation/relations.h"
#include "tests/testing/test_support.h"

namespace hslam::evaluation {
namespace {

struct PublishedOdometryError {
  const char* log;
  double translation_mean_m;
  double rotation_mean_deg;
};

void PrintTo(const PublishedOdometryError& published, std::ostream* os) {
  *os << published.log << " (" << published.translation_mean_m << " m, "
      << published.rotation_mean_deg << " deg)";
}

class SharedLogsMetricTest : public ::testing::TestWithParam<PublishedOdometryError> {};

TEST_P(SharedLogsMetricTest, LoggedOdometryMatchesPublishedRelationError) {
  const PublishedOdometryError& published = GetParam();
  const std::string name = published.log;
  HSLAM_REQUIRE_DATA("radish/" + name + ".clf.bz2", log_path);
  HSLAM_REQUIRE_DATA("radish/" + name + ".relations", relations_path);

  SensorLog log;
  const Status read = ReadCarmenLog(log_path, CarmenReaderOptions(), &log);
  ASSERT_TRUE(read.ok()) << read.message();
  const Trajectory odometry = OdometryAtScans(log);
  ASSERT_EQ(odometry.size(), log.ScansOf(0).size()) << "every FLASER line carries a pose";
  std::vector<Relation> relations;
  const Status read_relations = ReadRelations(relations_path, &relations);
  ASSERT_TRUE(read_relations.ok()) << read_relations.message();

  const RelationMetricResult result = EvaluateRelations(odometry, relations);
  std::printf(
      "%s: %d relations used, %d unmatched; all: trans %.4f ± %.4f m, rot %.3f ± %.3f deg; "
      "local (%d): trans %.4f ± %.4f m, rot %.3f ± %.3f deg\n",
      name.c_str(), result.all.count, result.unmatched, result.all.translation_m.mean,
      result.all.translation_m.std, result.all.rotation_deg.mean, result.all.rotation_deg.std,
      result.local.count, result.local.translation_m.mean, result.local.translation_m.std,
      result.local.rotation_deg.mean, result.local.rotation_deg.std);

  // Every relation is stamped with a laser time of the log, so all must match.
  EXPECT_EQ(result.unmatched, 0);
  EXPECT_EQ(result.all.count, static_cast<int>(relations.size()));
  EXPECT_NEAR(result.all.translation_m.mean, published.translation_mean_m,
              0.01 * published.translation_mean_m);
  EXPECT_NEAR(result.all.rotation_deg.mean, published.rotation_mean_deg,
              0.01 * published.rotation_mean_deg);
}

INSTANTIATE_TEST_SUITE_P(Radish, SharedLogsMetricTest,
                         ::testing::Values(PublishedOdometryError{"intel", 7.37, 39.2},
                                           PublishedOdometryError{"aces", 0.55, 2.33},
                                           PublishedOdometryError{"fr079", 6.51, 30.3}),
                         [](const ::testing::TestParamInfo<PublishedOdometryError>& info) {
                           return std::string(info.param.log);
                         });

}  // namespace
}  // namespace hslam::evaluation
