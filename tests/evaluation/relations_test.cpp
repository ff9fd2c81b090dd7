#include "evaluation/relations.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/testing/test_support.h"

namespace hslam::evaluation {
namespace {

using ::hslam::testing::TemporaryDirectory;
using ::hslam::testing::WriteTextFile;

constexpr double kDegToRad = M_PI / 180.0;

// Ground truth along a gentle curve, one pose per second at t = 100, 101, ...
Trajectory CurvedGroundTruth(int poses) {
  Trajectory trajectory;
  Pose2 pose(2.0, -1.0, 0.3);
  for (int i = 0; i < poses; ++i) {
    trajectory.push_back({100.0 + i, pose});
    pose = pose * Pose2(0.8, 0.05, 0.12);
  }
  return trajectory;
}

Relation RelationBetween(const StampedPose& a, const StampedPose& b) {
  return {a.time_s, b.time_s, Between(a.pose, b.pose)};
}

class ReadRelationsTest : public ::testing::Test {
 protected:
  // Writes `text` to a fresh file, sets `path` to it and reads it back.
  Status ReadFromText(const std::string& text, std::vector<Relation>* relations,
                      std::string* path) {
    *path = directory_.File("test.relations");
    WriteTextFile(*path, text);
    return ReadRelations(*path, relations);
  }

  TemporaryDirectory directory_;
};

TEST_F(ReadRelationsTest, ParsesValuesCommentsAndBlankLines) {
  std::vector<Relation> relations;
  std::string path;
  const Status status = ReadFromText(
      "# t1 t2 x y z roll pitch yaw\n"
      "90.239599 90.719599 0.422330 -0.000750 0.000000 0.000000 0.000000 0.017260\n"
      "\n"
      "  91.5\t93.25 -1.5 2.0 7.0 0.1 0.2 -3.0  \r\n",
      &relations, &path);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(relations.size(), 2u);
  EXPECT_DOUBLE_EQ(relations[0].t1_s, 90.239599);
  EXPECT_DOUBLE_EQ(relations[0].t2_s, 90.719599);
  EXPECT_DOUBLE_EQ(relations[0].T_1_2.x, 0.422330);
  EXPECT_DOUBLE_EQ(relations[0].T_1_2.y, -0.000750);
  EXPECT_DOUBLE_EQ(relations[0].T_1_2.yaw, 0.017260);
  // The yaw is the 8th column; z, roll and pitch do not leak into the planar pose.
  EXPECT_DOUBLE_EQ(relations[1].t1_s, 91.5);
  EXPECT_DOUBLE_EQ(relations[1].t2_s, 93.25);
  EXPECT_DOUBLE_EQ(relations[1].T_1_2.x, -1.5);
  EXPECT_DOUBLE_EQ(relations[1].T_1_2.y, 2.0);
  EXPECT_DOUBLE_EQ(relations[1].T_1_2.yaw, -3.0);
}

TEST_F(ReadRelationsTest, WrongValueCountNamesFileAndLine) {
  std::vector<Relation> relations;
  std::string path;
  const Status status = ReadFromText(
      "# header\n"
      "1 2 0 0 0 0 0 0\n"
      "3 4 0.5 0 0 0 0\n",
      &relations, &path);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_NE(status.message().find(path + ":3:"), std::string::npos) << status.message();
  EXPECT_NE(status.message().find("got 7"), std::string::npos) << status.message();
}

TEST_F(ReadRelationsTest, NonNumberNamesFileLineAndToken) {
  std::vector<Relation> relations;
  std::string path;
  const Status status = ReadFromText("1 2 0 0 0 0 0 0\n1 2 0 abc 0 0 0 0\n", &relations, &path);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find(path + ":2:"), std::string::npos) << status.message();
  EXPECT_NE(status.message().find("'abc'"), std::string::npos) << status.message();
}

TEST_F(ReadRelationsTest, NonFiniteValueIsAnError) {
  std::vector<Relation> relations;
  std::string path;
  const Status status = ReadFromText("1 2 0 0 0 0 0 nan\n", &relations, &path);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find(path + ":1:"), std::string::npos) << status.message();
}

TEST_F(ReadRelationsTest, FileWithoutRelationsIsAnError) {
  std::vector<Relation> relations;
  std::string path;
  const Status status = ReadFromText("# only a comment\n\n", &relations, &path);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
}

TEST_F(ReadRelationsTest, MissingFileNamesThePath) {
  std::vector<Relation> relations;
  const std::string path = "/nonexistent/dir/missing.relations";
  const Status status = ReadRelations(path, &relations);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
}

TEST(EvaluateRelationsTest, TrajectoryEqualToGroundTruthHasNoError) {
  const Trajectory truth = CurvedGroundTruth(20);
  std::vector<Relation> relations;
  for (size_t i = 0; i + 3 < truth.size(); ++i)
    relations.push_back(RelationBetween(truth[i], truth[i + 3]));
  const RelationMetricResult result = EvaluateRelations(truth, relations);
  EXPECT_EQ(result.relations, static_cast<int>(relations.size()));
  EXPECT_EQ(result.unmatched, 0);
  EXPECT_EQ(result.all.count, static_cast<int>(relations.size()));
  EXPECT_NEAR(result.all.translation_m.mean, 0.0, 1e-12);
  EXPECT_NEAR(result.all.rotation_deg.mean, 0.0, 1e-9);
}

TEST(EvaluateRelationsTest, GloballyMovedTrajectoryHasNoError) {
  // Relations are relative: a rigid motion of the whole estimate changes nothing.
  const Trajectory truth = CurvedGroundTruth(20);
  std::vector<Relation> relations;
  for (size_t i = 0; i + 5 < truth.size(); ++i)
    relations.push_back(RelationBetween(truth[i], truth[i + 5]));
  Trajectory moved = truth;
  const Pose2 T_other_world(-30.0, 12.0, 2.5);
  for (StampedPose& stamped : moved) stamped.pose = T_other_world * stamped.pose;
  const RelationMetricResult result = EvaluateRelations(moved, relations);
  EXPECT_EQ(result.all.count, static_cast<int>(relations.size()));
  EXPECT_NEAR(result.all.translation_m.mean, 0.0, 1e-9);
  EXPECT_NEAR(result.all.rotation_deg.mean, 0.0, 1e-9);
}

TEST(EvaluateRelationsTest, KnownPerRelationErrorsGiveHandComputedStatistics) {
  // Relations (0→1) and (2→3); the estimate moves only the end pose of each relation by a
  // motion E in its own frame, so δ = r·E and the relation's error is exactly (|E.xy|, |E.yaw|):
  // 0.1 m / 1° and 0.3 m / 3°.
  const Trajectory truth = CurvedGroundTruth(4);
  const std::vector<Relation> relations = {RelationBetween(truth[0], truth[1]),
                                           RelationBetween(truth[2], truth[3])};
  Trajectory estimate = truth;
  estimate[1].pose = truth[1].pose * Pose2(0.06, -0.08, 1.0 * kDegToRad);
  estimate[3].pose = truth[3].pose * Pose2(0.0, 0.3, -3.0 * kDegToRad);
  const RelationMetricResult result = EvaluateRelations(estimate, relations);
  ASSERT_EQ(result.all.count, 2);
  EXPECT_NEAR(result.all.translation_m.mean, 0.2, 1e-12);
  // Sample deviation: sqrt(((0.1 − 0.2)² + (0.3 − 0.2)²) / (2 − 1)).
  EXPECT_NEAR(result.all.translation_m.std, std::sqrt(0.02), 1e-12);
  EXPECT_NEAR(result.all.rotation_deg.mean, 2.0, 1e-9);
  EXPECT_NEAR(result.all.rotation_deg.std, std::sqrt(2.0), 1e-9);
  // Squared: 0.01 and 0.09 m², 1 and 9 deg².
  EXPECT_NEAR(result.all.translation_sq_m2.mean, 0.05, 1e-12);
  EXPECT_NEAR(result.all.translation_sq_m2.std, std::sqrt(2.0 * 0.04 * 0.04), 1e-12);
  EXPECT_NEAR(result.all.rotation_sq_deg2.mean, 5.0, 1e-8);
  EXPECT_NEAR(result.all.rotation_sq_deg2.std, std::sqrt(32.0), 1e-8);
}

TEST(EvaluateRelationsTest, ConstantHeadingBiasGivesChordError) {
  // Every estimated heading off by b, positions exact: δ.yaw is unchanged and δ.xy is r.xy
  // rotated by −b, so the translational error of a relation of length L is 2·L·sin(b/2).
  const Trajectory truth = CurvedGroundTruth(12);
  std::vector<Relation> relations;
  double expected_sum_m = 0.0;
  for (size_t i = 0; i + 2 < truth.size(); ++i) {
    relations.push_back(RelationBetween(truth[i], truth[i + 2]));
    expected_sum_m += 2.0 * relations.back().T_1_2.Norm() * std::sin(0.5 * 5.0 * kDegToRad);
  }
  Trajectory estimate = truth;
  for (StampedPose& stamped : estimate)
    stamped.pose = Pose2(stamped.pose.x, stamped.pose.y, stamped.pose.yaw + 5.0 * kDegToRad);
  const RelationMetricResult result = EvaluateRelations(estimate, relations);
  ASSERT_EQ(result.all.count, static_cast<int>(relations.size()));
  EXPECT_NEAR(result.all.translation_m.mean, expected_sum_m / relations.size(), 1e-12);
  EXPECT_GT(result.all.translation_m.mean, 0.1);
  EXPECT_NEAR(result.all.rotation_deg.mean, 0.0, 1e-9);
}

TEST(EvaluateRelationsTest, RotationalErrorIsWrapped) {
  // Relation says +179°, estimate turns −179°: the error is 2°, not 358°.
  const Trajectory estimate = {{1.0, Pose2(0, 0, 0)}, {2.0, Pose2(1, 0, -179.0 * kDegToRad)}};
  const std::vector<Relation> relations = {{1.0, 2.0, Pose2(1, 0, 179.0 * kDegToRad)}};
  const RelationMetricResult result = EvaluateRelations(estimate, relations);
  ASSERT_EQ(result.all.count, 1);
  EXPECT_NEAR(result.all.rotation_deg.mean, 2.0, 1e-9);
  EXPECT_NEAR(result.all.translation_m.mean, 0.0, 1e-12);
  // One value has no sample deviation.
  EXPECT_TRUE(std::isnan(result.all.rotation_deg.std));
}

TEST(EvaluateRelationsTest, UsesNearestPoseWithinTenthOfASecond) {
  // Poses at 10.00 (wrong) and 10.06 (right) around t1 = 10.04: the nearer one must be used.
  const Trajectory estimate = {{10.00, Pose2(5, 5, 1)},
                               {10.06, Pose2(0, 0, 0)},
                               {12.08, Pose2(1, 0, 0)},  // 0.08 s from t2 of the first
                               {20.00, Pose2(0, 0, 0)}};
  const std::vector<Relation> relations = {
      {10.04, 12.00, Pose2(1, 0, 0)},  // matched: 0.02 s and 0.08 s away
      {10.04, 12.25, Pose2(1, 0, 0)},  // t2 is 0.17 s from the nearest pose: unmatched
      {19.85, 20.00, Pose2(0, 0, 0)},  // t1 is 0.15 s away (pose at 20.00 would be nearest)
  };
  const RelationMetricResult result = EvaluateRelations(estimate, relations);
  EXPECT_EQ(result.relations, 3);
  EXPECT_EQ(result.unmatched, 2);
  ASSERT_EQ(result.all.count, 1);
  EXPECT_NEAR(result.all.translation_m.mean, 0.0, 1e-12);
  EXPECT_NEAR(result.all.rotation_deg.mean, 0.0, 1e-12);
}

TEST(EvaluateRelationsTest, MatchingToleranceIsAnOption) {
  const Trajectory estimate = {{0.0, Pose2(0, 0, 0)}, {1.0, Pose2(1, 0, 0)}};
  const std::vector<Relation> relations = {{0.05, 1.05, Pose2(1, 0, 0)}};
  RelationMetricOptions options;
  EXPECT_EQ(EvaluateRelations(estimate, relations, options).all.count, 1);
  options.max_time_difference_s = 0.04;
  const RelationMetricResult strict = EvaluateRelations(estimate, relations, options);
  EXPECT_EQ(strict.all.count, 0);
  EXPECT_EQ(strict.unmatched, 1);
}

TEST(EvaluateRelationsTest, UnsortedTrajectoryGivesTheSameResult) {
  const Trajectory truth = CurvedGroundTruth(10);
  std::vector<Relation> relations;
  for (size_t i = 0; i + 1 < truth.size(); ++i)
    relations.push_back(RelationBetween(truth[i], truth[i + 1]));
  Trajectory estimate = truth;
  // Each pose shifted 0.01 m further along the world x axis: every relation is 0.01 m off.
  for (size_t i = 0; i < estimate.size(); ++i)
    estimate[i].pose = Pose2(0.01 * i, 0.0, 0.0) * estimate[i].pose;
  const RelationMetricResult sorted = EvaluateRelations(estimate, relations);
  Trajectory shuffled = {estimate[7], estimate[2], estimate[9], estimate[0], estimate[4],
                         estimate[1], estimate[8], estimate[3], estimate[6], estimate[5]};
  const RelationMetricResult unsorted = EvaluateRelations(shuffled, relations);
  EXPECT_EQ(unsorted.all.count, sorted.all.count);
  EXPECT_EQ(unsorted.unmatched, 0);
  EXPECT_DOUBLE_EQ(unsorted.all.translation_m.mean, sorted.all.translation_m.mean);
  EXPECT_NEAR(sorted.all.translation_m.mean, 0.01, 1e-12);
}

TEST(EvaluateRelationsTest, LocalStatisticsKeepOnlyShortRelations) {
  // Relations over 1 s, 5 s (the limit, included) and 8 s with errors 0.1, 0.2 and 0.9 m.
  const Trajectory truth = CurvedGroundTruth(12);
  const std::vector<Relation> relations = {RelationBetween(truth[0], truth[1]),
                                           RelationBetween(truth[1], truth[6]),
                                           RelationBetween(truth[2], truth[10])};
  Trajectory estimate = truth;
  estimate[1].pose = truth[1].pose * Pose2(0.1, 0.0, 0.0);
  // truth[1] moved, so the second relation starts from the moved pose: its end moves too.
  estimate[6].pose = estimate[1].pose * Between(truth[1].pose, truth[6].pose) * Pose2(0, 0.2, 0);
  estimate[10].pose = truth[10].pose * Pose2(-0.9, 0.0, 2.0 * kDegToRad);
  const RelationMetricResult result = EvaluateRelations(estimate, relations);
  ASSERT_EQ(result.all.count, 3);
  EXPECT_NEAR(result.all.translation_m.mean, (0.1 + 0.2 + 0.9) / 3.0, 1e-12);
  ASSERT_EQ(result.local.count, 2);
  EXPECT_NEAR(result.local.translation_m.mean, 0.15, 1e-12);
  EXPECT_NEAR(result.local.rotation_deg.mean, 0.0, 1e-9);
  EXPECT_NEAR(result.all.rotation_deg.mean, 2.0 / 3.0, 1e-9);
}

TEST(EvaluateRelationsTest, LocalSpanUsesAbsoluteTimeDifference) {
  // A relation written backwards in time (t2 < t1) is still short.
  const Trajectory truth = CurvedGroundTruth(4);
  const std::vector<Relation> relations = {RelationBetween(truth[3], truth[1])};
  const RelationMetricResult result = EvaluateRelations(truth, relations);
  EXPECT_EQ(result.local.count, 1);
}

TEST(EvaluateRelationsTest, NoMatchGivesZeroCountAndNaN) {
  const Trajectory estimate = {{0.0, Pose2()}, {1.0, Pose2(1, 0, 0)}};
  const std::vector<Relation> relations = {{50.0, 51.0, Pose2(1, 0, 0)},
                                           {60.0, 61.0, Pose2(1, 0, 0)}};
  const RelationMetricResult result = EvaluateRelations(estimate, relations);
  EXPECT_EQ(result.unmatched, 2);
  EXPECT_EQ(result.all.count, 0);
  EXPECT_EQ(result.local.count, 0);
  EXPECT_TRUE(std::isnan(result.all.translation_m.mean));
  EXPECT_TRUE(std::isnan(result.all.rotation_deg.mean));
}

TEST(EvaluateRelationsTest, EmptyTrajectoryMatchesNothing) {
  const std::vector<Relation> relations = {{0.0, 1.0, Pose2(1, 0, 0)}};
  const RelationMetricResult result = EvaluateRelations(Trajectory(), relations);
  EXPECT_EQ(result.unmatched, 1);
  EXPECT_EQ(result.all.count, 0);
}

TEST(RelationMetricOptionsTest, RejectsNegativeTolerance) {
  RelationMetricOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why));
  options.max_time_difference_s = -0.1;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("max_time_difference_s"), std::string::npos);
}

}  // namespace
}  // namespace hslam::evaluation
