// End-to-end tests of `hslam evaluate` on small synthetic trajectories and relations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/trajectory_io.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using ::hslam::testing::JsonNumber;
using ::hslam::testing::RunHslam;
using ::hslam::testing::TemporaryDirectory;
using ::hslam::testing::WriteTextFile;

constexpr double kDegToRad = M_PI / 180.0;

class EvaluateCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Relation (100→101) has error 0.1 m / 1°, (102→103) 0.3 m / 3°; (200→201) has no pose.
    trajectory_ = directory_.File("estimate.tum");
    ASSERT_TRUE(WriteTumTrajectory(trajectory_, {{100.0, Pose2(0, 0, 0)},
                                                 {101.0, Pose2(1.1, 0, 1.0 * kDegToRad)},
                                                 {102.0, Pose2(2, 0, 0)},
                                                 {103.0, Pose2(3, 0.3, 3.0 * kDegToRad)}})
                    .ok());
    relations_ = directory_.File("test.relations");
    WriteTextFile(relations_,
                  "# t1 t2 x y z roll pitch yaw\n"
                  "100.0 101.0 1 0 0 0 0 0\n"
                  "102.0 103.0 1 0 0 0 0 0\n"
                  "200.0 201.0 1 0 0 0 0 0\n");
  }

  TemporaryDirectory directory_;
  std::string trajectory_;
  std::string relations_;
};

TEST_F(EvaluateCommandTest, PrintsRelationStatistics) {
  std::string out, err;
  ASSERT_EQ(
      RunHslam("evaluate --trajectory " + trajectory_ + " --relations " + relations_, &out, &err),
      0)
      << err;
  EXPECT_NE(out.find("relations: 2 used, 1 unmatched"), std::string::npos) << out;
  // Means 0.2 m and 2°, sample deviations √0.02 = 0.1414 m and √2 = 1.414°.
  EXPECT_NE(out.find("trans 0.2000 ± 0.1414 m"), std::string::npos) << out;
  EXPECT_NE(out.find("rot 2.000 ± 1.414 deg"), std::string::npos) << out;
  EXPECT_NE(out.find("local (<= 5 s):"), std::string::npos) << out;
  EXPECT_NE(out.find("squared: trans 0.05 ± 0.0565685 m^2"), std::string::npos) << out;
}

// A trajectory that matches under half of the relations (an interrupted run) is refused
// unless asked for.
TEST_F(EvaluateCommandTest, UnderHalfOfTheRelationsIsRefusedUnlessAllowed) {
  const std::string sparse = directory_.File("sparse.relations");
  WriteTextFile(sparse,
                "100.0 101.0 1 0 0 0 0 0\n"
                "200.0 201.0 1 0 0 0 0 0\n"
                "300.0 301.0 1 0 0 0 0 0\n");
  std::string out, err;
  EXPECT_EQ(RunHslam("evaluate --trajectory " + trajectory_ + " --relations " + sparse, &out, &err),
            2);
  EXPECT_NE(err.find("matches only 1 of the 3 relations"), std::string::npos) << err;
  EXPECT_NE(err.find("--allow-partial"), std::string::npos) << err;
  ASSERT_EQ(
      RunHslam("evaluate --allow-partial --trajectory " + trajectory_ + " --relations " + sparse,
               &out, &err),
      0)
      << err;
  EXPECT_NE(out.find("relations: 1 used, 2 unmatched"), std::string::npos) << out;
}

TEST_F(EvaluateCommandTest, JsonHasTheRelationStatistics) {
  std::string out, err;
  ASSERT_EQ(RunHslam("evaluate --json --trajectory " + trajectory_ + " --relations " + relations_,
                     &out, &err),
            0)
      << err;
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.front(), '{');
  EXPECT_EQ(JsonNumber(out, {"relations", "total"}), 3);
  EXPECT_EQ(JsonNumber(out, {"relations", "used"}), 2);
  EXPECT_EQ(JsonNumber(out, {"relations", "unmatched"}), 1);
  EXPECT_NEAR(JsonNumber(out, {"all", "translation_m", "mean"}), 0.2, 1e-9) << out;
  EXPECT_NEAR(JsonNumber(out, {"all", "translation_m", "std"}), std::sqrt(0.02), 1e-9);
  EXPECT_NEAR(JsonNumber(out, {"all", "rotation_deg", "mean"}), 2.0, 1e-6);
  EXPECT_NEAR(JsonNumber(out, {"all", "translation_sq_m2", "mean"}), 0.05, 1e-9);
  EXPECT_NEAR(JsonNumber(out, {"all", "rotation_sq_deg2", "mean"}), 5.0, 1e-5);
  EXPECT_EQ(JsonNumber(out, {"local", "max_span_s"}), 5.0);
  EXPECT_EQ(JsonNumber(out, {"local", "count"}), 2);
  EXPECT_NEAR(JsonNumber(out, {"local", "translation_m", "mean"}), 0.2, 1e-9);
}

TEST_F(EvaluateCommandTest, GroundTruthGivesAteAndRpe) {
  // Ground truth along x in 0.25 m steps; the estimate steps 0.3 m and is rigidly moved:
  // RPE over 1 m (4 steps) is 0.2 m per pair.
  Trajectory truth, estimate;
  const Pose2 T_other_world(5.0, -2.0, 0.4);
  for (int i = 0; i < 17; ++i) {
    truth.push_back({10.0 + 0.1 * i, Pose2(0.25 * i, 0, 0)});
    estimate.push_back({10.0 + 0.1 * i, T_other_world * Pose2(0.3 * i, 0, 0)});
  }
  const std::string truth_path = directory_.File("groundtruth.tum");
  const std::string estimate_path = directory_.File("scaled.tum");
  ASSERT_TRUE(WriteTumTrajectory(truth_path, truth).ok());
  ASSERT_TRUE(WriteTumTrajectory(estimate_path, estimate).ok());

  std::string out, err;
  ASSERT_EQ(RunHslam("evaluate --trajectory " + estimate_path + " --groundtruth " + truth_path,
                     &out, &err),
            0)
      << err;
  EXPECT_NE(out.find("groundtruth: 17 poses matched, 0 unmatched"), std::string::npos) << out;
  EXPECT_NE(out.find("ATE position:"), std::string::npos) << out;
  EXPECT_NE(out.find("RPE (1 m) trans:"), std::string::npos) << out;

  ASSERT_EQ(RunHslam("evaluate --trajectory " + estimate_path + " --groundtruth " + truth_path +
                         " --json",
                     &out, &err),
            0)
      << err;
  EXPECT_EQ(JsonNumber(out, {"poses", "matched"}), 17);
  EXPECT_EQ(JsonNumber(out, {"ate", "position_m", "count"}), 17);
  // Aligned at the centroid: errors 0.05·|i − 8| m, mean 0.05·72/17.
  EXPECT_NEAR(JsonNumber(out, {"ate", "position_m", "mean"}), 0.05 * 72.0 / 17.0, 1e-5) << out;
  EXPECT_NEAR(JsonNumber(out, {"ate", "position_m", "max"}), 0.4, 1e-5);
  EXPECT_NEAR(JsonNumber(out, {"ate", "heading_deg", "max"}), 0.0, 1e-4);
  EXPECT_EQ(JsonNumber(out, {"rpe", "translation_m", "count"}), 13);
  EXPECT_NEAR(JsonNumber(out, {"rpe", "translation_m", "mean"}), 0.2, 1e-5) << out;
}

TEST_F(EvaluateCommandTest, NeedsExactlyOneReference) {
  std::string err;
  EXPECT_EQ(RunHslam("evaluate --trajectory " + trajectory_, nullptr, &err), 2);
  EXPECT_NE(err.find("exactly one of --relations or --groundtruth"), std::string::npos) << err;
  EXPECT_EQ(RunHslam("evaluate --trajectory " + trajectory_ + " --relations " + relations_ +
                         " --groundtruth " + trajectory_,
                     nullptr, &err),
            2);
  EXPECT_NE(err.find("exactly one"), std::string::npos) << err;
  EXPECT_EQ(RunHslam("evaluate --relations " + relations_, nullptr, &err), 2);
  EXPECT_NE(err.find("--trajectory"), std::string::npos) << err;
}

TEST_F(EvaluateCommandTest, MissingFilesAreNamed) {
  std::string err;
  const std::string missing = directory_.File("no-such.tum");
  EXPECT_EQ(
      RunHslam("evaluate --trajectory " + missing + " --relations " + relations_, nullptr, &err),
      2);
  EXPECT_NE(err.find(missing), std::string::npos) << err;
  const std::string missing_relations = directory_.File("no-such.relations");
  EXPECT_EQ(RunHslam("evaluate --trajectory " + trajectory_ + " --relations " + missing_relations,
                     nullptr, &err),
            2);
  EXPECT_NE(err.find(missing_relations), std::string::npos) << err;
  EXPECT_EQ(
      RunHslam("evaluate --trajectory " + trajectory_ + " --groundtruth " + missing, nullptr, &err),
      2);
  EXPECT_NE(err.find(missing), std::string::npos) << err;
}

TEST_F(EvaluateCommandTest, BadRelationsLineNamesFileAndLine) {
  const std::string bad = directory_.File("bad.relations");
  WriteTextFile(bad, "100.0 101.0 1 0 0 0 0 0\n100.0 oops 1 0 0 0 0 0\n");
  std::string out, err;
  EXPECT_EQ(RunHslam("evaluate --trajectory " + trajectory_ + " --relations " + bad, &out, &err),
            2);
  EXPECT_NE(err.find(bad + ":2:"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_TRUE(out.empty()) << out;
}

TEST_F(EvaluateCommandTest, TrajectoryMatchingNoRelationIsAnError) {
  const std::string far = directory_.File("far.relations");
  WriteTextFile(far, "500.0 501.0 1 0 0 0 0 0\n600.0 601.0 1 0 0 0 0 0\n");
  std::string out, err;
  EXPECT_EQ(RunHslam("evaluate --trajectory " + trajectory_ + " --relations " + far, &out, &err),
            2);
  EXPECT_NE(err.find("matches none of the 2 relations"), std::string::npos) << err;
  EXPECT_TRUE(out.empty()) << out;
}

}  // namespace
}  // namespace hslam
