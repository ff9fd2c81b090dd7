#include "frontend/fused_prediction.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/testing/test_support.h"

namespace hslam::frontend {
namespace {

using ::hslam::testing::PoseNear;

PsmResult ConvergedMatch(const Pose2& T_ref_cur, double error_m,
                         const Eigen::Vector3d& information_diagonal) {
  PsmResult psm;
  psm.status = PsmStatus::kConverged;
  psm.T_ref_cur = T_ref_cur;
  psm.error_m = error_m;
  psm.information = information_diagonal.asDiagonal();
  psm.associated = 300;
  return psm;
}

FusedPredictionOptions ScalarOptions() {
  FusedPredictionOptions options;
  options.mode = FusedPredictionMode::kScalar;
  return options;
}

TEST(FusedPredictionTest, ScalarWeightFollowsEquationOne) {
  const FusedPredictionOptions options;
  EXPECT_DOUBLE_EQ(ScalarScanWeight(0.02, 0.0, options), 0.5);  // the documented default
  EXPECT_DOUBLE_EQ(ScalarScanWeight(0.04, 0.1, options), 0.35);
  EXPECT_DOUBLE_EQ(ScalarScanWeight(0.04, -0.1, options), 0.35);  // a right turn counts too
  EXPECT_DOUBLE_EQ(ScalarScanWeight(0.005, 0.0, options), 1.0);   // clamped at 1
  EXPECT_DOUBLE_EQ(ScalarScanWeight(0.02, 0.8, options), 1.0);
  EXPECT_NEAR(ScalarScanWeight(1e9, 0.0, options), 0.0, 1e-9);
  FusedPredictionOptions no_gain;
  no_gain.scan_gain_m = 0.0;
  EXPECT_DOUBLE_EQ(ScalarScanWeight(0.02, 0.0, no_gain), 0.0);  // clamped at 0
}

TEST(FusedPredictionTest, ZeroPsmErrorTrustsPsmWithoutNan) {
  EXPECT_DOUBLE_EQ(ScalarScanWeight(0.0, 0.0, {}), 1.0);
  EXPECT_DOUBLE_EQ(ScalarScanWeight(-0.01, 0.0, {}), 1.0);
  const Pose2 psm_motion(0.3, 0.05, 0.1);
  for (const FusedPredictionMode mode :
       {FusedPredictionMode::kScalar, FusedPredictionMode::kPerDirection}) {
    FusedPredictionOptions options;
    options.mode = mode;
    const FusedPrediction fused = FuseOdometryAndPsm(
        Pose2(0.5, 0.1, 0.02), ConvergedMatch(psm_motion, 0.0, {1e6, 1e6, 1e6}), false, options);
    EXPECT_TRUE(std::isfinite(fused.motion.x) && std::isfinite(fused.motion.y) &&
                std::isfinite(fused.motion.yaw));
    EXPECT_TRUE(PoseNear(fused.motion, psm_motion, 1e-3, 1e-3));
    EXPECT_TRUE(fused.used_psm);
  }
}

TEST(FusedPredictionTest, ScalarBlendsByTheScanWeight) {
  const Pose2 odometry(0.5, 0.1, 0.0);
  const PsmResult psm = ConvergedMatch(Pose2(0.3, 0.0, 0.1), 0.02, {1e4, 1e4, 1e4});
  const FusedPrediction fused = FuseOdometryAndPsm(odometry, psm, false, ScalarOptions());
  EXPECT_DOUBLE_EQ(fused.scan_weight, 0.5);
  EXPECT_TRUE(fused.used_psm);
  EXPECT_TRUE(PoseNear(fused.motion, Pose2(0.4, 0.05, 0.05), 1e-12, 1e-12));
}

TEST(FusedPredictionTest, ScalarBlendsHeadingOnTheShorterArc) {
  FusedPredictionOptions options = ScalarOptions();
  options.scan_gain_m = 0.0;  // w_s = |turn| = 0.9
  const Pose2 odometry(0.1, 0.0, 0.9);
  const PsmResult psm = ConvergedMatch(Pose2(0.1, 0.0, -2.5), 0.02, {1e4, 1e4, 1e4});
  const FusedPrediction fused = FuseOdometryAndPsm(odometry, psm, false, options);
  EXPECT_NEAR(fused.scan_weight, 0.9, 1e-12);
  // 0.9 + 0.9 * wrap(-2.5 - 0.9): through +-pi, not through zero (a plain average: -2.16).
  EXPECT_NEAR(fused.motion.yaw, WrapAngle(0.9 + 0.9 * (2.0 * M_PI - 3.4)), 1e-12);
}

TEST(FusedPredictionTest, ScalarCorridorTakesOdometryAlongTheCorridor) {
  const Pose2 odometry(0.5, 0.3, 0.05);
  PsmResult psm = ConvergedMatch(Pose2(0.2, 0.4, 0.01), 0.02, {1e2, 1e2, 1e6});
  psm.corridor = true;
  psm.corridor_direction_rad = M_PI / 4.0;
  const FusedPrediction fused = FuseOdometryAndPsm(odometry, psm, false, ScalarOptions());
  // Along (1, 1)/sqrt2 odometry gives (0.4, 0.4); across (-1, 1)/sqrt2 PSM gives (-0.1, 0.1).
  EXPECT_TRUE(PoseNear(fused.motion, Pose2(0.3, 0.5, 0.01), 1e-12, 1e-12));
  EXPECT_TRUE(fused.used_psm);
}

TEST(FusedPredictionTest, PerDirectionCorridorTakesOdometryAlongIt) {
  const Pose2 odometry(0.5, 0.1, 0.02);
  PsmResult psm = ConvergedMatch(Pose2(0.3, 0.0, 0.0), 0.02, {1e-2, 1e6, 1e6});
  psm.corridor = true;
  psm.corridor_direction_rad = 0.0;
  const FusedPrediction fused = FuseOdometryAndPsm(odometry, psm, false, {});
  EXPECT_TRUE(PoseNear(fused.motion, Pose2(0.5, 0.0, 0.0), 1e-3, 1e-3));
  EXPECT_TRUE(fused.used_psm);
  EXPECT_NEAR(fused.scan_weight, 2.0 / 3.0, 0.01);  // y and yaw from PSM, x from odometry
}

TEST(FusedPredictionTest, PerDirectionFollowsTheMoreCertainEstimate) {
  const Pose2 odometry(0.5, 0.1, 0.02);
  const Pose2 psm_motion(0.3, 0.0, 0.0);
  const FusedPrediction certain =
      FuseOdometryAndPsm(odometry, ConvergedMatch(psm_motion, 0.02, {1e7, 1e7, 1e7}), false, {});
  EXPECT_TRUE(PoseNear(certain.motion, psm_motion, 1e-3, 1e-3));
  EXPECT_GT(certain.scan_weight, 0.99);
  const FusedPrediction vague =
      FuseOdometryAndPsm(odometry, ConvergedMatch(psm_motion, 0.02, {1e-3, 1e-3, 1e-3}), false, {});
  EXPECT_TRUE(PoseNear(vague.motion, odometry, 1e-3, 1e-3));
  EXPECT_LT(vague.scan_weight, 0.01);
}

TEST(FusedPredictionTest, LowWeightSumTrustsOdometry) {
  const Pose2 odometry(0.5, 0.1, 0.02);
  const PsmResult psm = ConvergedMatch(Pose2(0.3, 0.0, 0.0), 0.02, {1e6, 1e6, 1e6});
  for (const FusedPredictionOptions& options : {FusedPredictionOptions(), ScalarOptions()}) {
    const FusedPrediction fused = FuseOdometryAndPsm(odometry, psm, true, options);
    EXPECT_EQ(fused.motion.x, odometry.x);
    EXPECT_EQ(fused.motion.y, odometry.y);
    EXPECT_EQ(fused.motion.yaw, odometry.yaw);
    EXPECT_EQ(fused.scan_weight, 0.0);
    EXPECT_FALSE(fused.used_psm);
  }
}

TEST(FusedPredictionTest, FailedPsmGivesTheOdometryMotionExactly) {
  const Pose2 odometry(-0.2, 0.05, -0.3);
  for (const FusedPredictionOptions& options : {FusedPredictionOptions(), ScalarOptions()}) {
    for (const PsmStatus status :
         {PsmStatus::kTooFewPoints, PsmStatus::kNotConverged, PsmStatus::kDegenerate}) {
      PsmResult psm = ConvergedMatch(Pose2(0.3, 0.0, 0.0), 0.02, {1e6, 1e6, 1e6});
      psm.status = status;
      const FusedPrediction fused = FuseOdometryAndPsm(odometry, psm, false, options);
      EXPECT_EQ(fused.motion.x, odometry.x);
      EXPECT_EQ(fused.motion.y, odometry.y);
      EXPECT_EQ(fused.motion.yaw, odometry.yaw);
      EXPECT_FALSE(fused.used_psm);
    }
    PsmResult nan_error = ConvergedMatch(Pose2(0.3, 0.0, 0.0), std::nan(""), {1e6, 1e6, 1e6});
    EXPECT_FALSE(FuseOdometryAndPsm(odometry, nan_error, false, options).used_psm);
  }
}

TEST(FusedPredictionTest, LowWeightSumCondition) {
  const FusedPredictionOptions options;
  EXPECT_TRUE(IsLowWeightSum(0.0, options));
  EXPECT_TRUE(IsLowWeightSum(std::nan(""), options));
  EXPECT_TRUE(IsLowWeightSum(-1.0, options));
  EXPECT_TRUE(IsLowWeightSum(0.5 * options.low_weight_sum_threshold, options));
  EXPECT_FALSE(IsLowWeightSum(2.0 * options.low_weight_sum_threshold, options));
}

TEST(FusedPredictionTest, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(FusedPredictionOptions().IsValid(&why)) << why;
  EXPECT_TRUE(ScalarOptions().IsValid(&why)) << why;
  FusedPredictionOptions gain;
  gain.scan_gain_m = -0.01;
  EXPECT_FALSE(gain.IsValid(&why));
  EXPECT_FALSE(why.empty());
  FusedPredictionOptions sigma;
  sigma.odometry_sigma_m = 0.0;
  EXPECT_FALSE(sigma.IsValid(nullptr));
  FusedPredictionOptions growth;
  growth.odometry_sigma_rad_per_rad = -1.0;
  EXPECT_FALSE(growth.IsValid(nullptr));
  FusedPredictionOptions threshold;
  threshold.low_weight_sum_threshold = std::nan("");
  EXPECT_FALSE(threshold.IsValid(nullptr));
  FusedPredictionOptions mode;
  mode.mode = static_cast<FusedPredictionMode>(7);
  EXPECT_FALSE(mode.IsValid(nullptr));
}

}  // namespace
}  // namespace hslam::frontend
