#include "frontend/odometry_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "tests/testing/test_support.h"

namespace hslam::frontend {
namespace {

constexpr double kDegree = M_PI / 180.0;

// Encoders that count metres 5 % long, turn 10 % short and drift 0.2 rad (11°) per metre
// to the right: raw d = 1.05 d, raw dtheta = 0.9 dtheta - 0.2 d.
Pose2 BiasedOdometry(const Pose2& truth) {
  const double d = truth.Norm();
  return Pose2(1.05 * truth.x, 1.05 * truth.y, 0.9 * truth.yaw - 0.2 * d);
}

// Reference intervals of a robot alternating straight runs and turns.
Pose2 Interval(int i, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> length(0.3, 0.5), turn(-0.35, 0.35);
  return i % 4 == 3 ? Pose2(0.05, 0.0, turn(*rng)) : Pose2(length(*rng), 0.0, 0.02 * turn(*rng));
}

// Feeds `count` noise-free intervals driven with the biased encoders (or perfect ones).
void DriveBiased(int count, std::uint64_t seed, OdometryCalibration* calibration,
                 bool biased = true) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < count; ++i) {
    const Pose2 truth = Interval(i, &rng);
    calibration->Observe(biased ? BiasedOdometry(truth) : truth, truth, true);
  }
}

TEST(OdometryCalibrationTest, LearnsScaleTurnGainAndTurnPerMetre) {
  OdometryCalibration calibration;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const Pose2 truth = Interval(i, &rng);
    // The laser's view of the motion: 5 mm and 0.1° of noise.
    const Pose2 laser(truth.x + 0.005 * noise(rng), truth.y + 0.005 * noise(rng),
                      truth.yaw + 0.1 * kDegree * noise(rng));
    EXPECT_TRUE(calibration.Observe(BiasedOdometry(truth), laser, true));
  }
  EXPECT_EQ(calibration.samples(), 300);
  EXPECT_EQ(calibration.outliers(), 0);
  // d = raw d / 1.05; dtheta = (raw dtheta + 0.2 d) / 0.9 = raw dtheta / 0.9 + 0.2116 raw d.
  EXPECT_NEAR(calibration.scale(), 1.0 / 1.05, 0.005);
  EXPECT_NEAR(calibration.turn_gain(), 1.0 / 0.9, 0.02);
  EXPECT_NEAR(calibration.turn_per_metre(), 0.2 / (1.05 * 0.9), 0.01);
  // Corrected, a 10 m straight run and a quarter turn on the spot lose all but a few per
  // cent of their heading error (the prior shrinks the estimates a little).
  const Pose2 raw_straight = BiasedOdometry(Pose2(10.0, 0.0, 0.0));
  const Pose2 straight = calibration.Apply(raw_straight);
  EXPECT_NEAR(straight.x, 10.0, 0.05);
  EXPECT_LT(std::abs(straight.yaw), 0.03 * std::abs(raw_straight.yaw));
  const Pose2 turn = calibration.Apply(BiasedOdometry(Pose2(0.0, 0.0, M_PI / 2)));
  EXPECT_NEAR(turn.yaw, M_PI / 2, 2.0 * kDegree);
}

TEST(OdometryCalibrationTest, CorrectAccumulatesCalibratedIncrements) {
  OdometryCalibration calibration;
  DriveBiased(200, 2, &calibration);
  // Drive a 4 m square by the biased encoders: the corrected poses close it.
  Pose2 truth(2.0, 1.0, 0.3);
  Pose2 raw = truth;
  EXPECT_TRUE(testing::PoseNear(calibration.Correct(raw), truth, 1e-12, 1e-12));  // the start
  for (int side = 0; side < 4; ++side) {
    for (int step = 0; step < 40; ++step) {
      const Pose2 motion(0.1, 0.0, 0.0);
      truth = truth * motion;
      raw = raw * BiasedOdometry(motion);
      calibration.Correct(raw);
    }
    const Pose2 turn(0.0, 0.0, M_PI / 2);
    truth = truth * turn;
    raw = raw * BiasedOdometry(turn);
  }
  // Uncorrected the square is open by metres; corrected, by a tenth of that.
  const Pose2 corrected = calibration.Correct(raw);
  const double raw_error = Between(truth, raw).Norm();
  EXPECT_GT(raw_error, 3.0);
  EXPECT_LT(Between(truth, corrected).Norm(), 0.1 * raw_error);
  EXPECT_LT(std::abs(WrapAngle(corrected.yaw - truth.yaw)),
            0.1 * std::abs(WrapAngle(raw.yaw - truth.yaw)));
}

TEST(OdometryCalibrationTest, CorridorSamplesLeaveTheScaleAlone) {
  OdometryCalibration calibration;
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Pose2 truth = Interval(i, &rng);
    // Along a corridor the laser's translation is the guess, not a measurement.
    calibration.Observe(BiasedOdometry(truth), Pose2(0.0, 0.0, truth.yaw), false);
  }
  EXPECT_DOUBLE_EQ(calibration.scale(), 1.0);
  EXPECT_NEAR(calibration.turn_per_metre(), 0.2 / (1.05 * 0.9), 0.015);
}

TEST(OdometryCalibrationTest, SlipsAndWrongMatchesAreNotSamples) {
  OdometryCalibration calibration;
  DriveBiased(100, 4, &calibration);
  const double scale = calibration.scale(), per_metre = calibration.turn_per_metre();
  // Wheels spinning on the spot, a match 40° off: nothing any bounded calibration explains.
  EXPECT_FALSE(calibration.Observe(Pose2(0.5, 0.0, 0.0), Pose2(0.0, 0.0, 0.0), true));
  EXPECT_FALSE(calibration.Observe(Pose2(0.4, 0.0, 0.0), Pose2(0.4, 0.0, 40.0 * kDegree), true));
  EXPECT_EQ(calibration.outliers(), 2);
  EXPECT_EQ(calibration.samples(), 100);
  EXPECT_DOUBLE_EQ(calibration.scale(), scale);
  EXPECT_DOUBLE_EQ(calibration.turn_per_metre(), per_metre);
  // Standing still says nothing.
  EXPECT_FALSE(calibration.Observe(Pose2(), Pose2(), true));
  EXPECT_EQ(calibration.outliers(), 2);
}

TEST(OdometryCalibrationTest, AJumpPassesUncorrected) {
  OdometryCalibration calibration;
  DriveBiased(100, 6, &calibration);
  ASSERT_GT(calibration.turn_per_metre(), 0.15);
  // A logging glitch moves the odometry 5.8 km: corrected, its length times the turn per
  // metre would turn the robot by a random angle.
  calibration.Correct(Pose2());
  const Pose2 jumped = calibration.Correct(Pose2(5000.0, -3000.0, 0.0));
  EXPECT_DOUBLE_EQ(jumped.x, 5000.0);
  EXPECT_DOUBLE_EQ(jumped.y, -3000.0);
  EXPECT_DOUBLE_EQ(jumped.yaw, 0.0);
  // Wheel travel after it is corrected again.
  const Pose2 next = calibration.Correct(jumped * Pose2(0.5, 0.0, 0.0));
  EXPECT_GT(Between(jumped, next).yaw, 0.05);
}

TEST(OdometryCalibrationTest, FollowsAChangeWithinTheForgettingDistance) {
  OdometryCalibrationOptions options;
  options.forgetting_m = 20.0;
  OdometryCalibration calibration(options);
  DriveBiased(200, 5, &calibration);  // about 60 m with the bias
  EXPECT_LT(calibration.scale(), 0.96);
  DriveBiased(300, 7, &calibration, false);  // about 90 m with perfect encoders
  EXPECT_NEAR(calibration.scale(), 1.0, 0.005);
  EXPECT_NEAR(calibration.turn_per_metre(), 0.0, 0.01);
}

TEST(OdometryCalibrationTest, DisabledPassesTheOdometryThrough) {
  OdometryCalibrationOptions options;
  options.enabled = false;
  OdometryCalibration calibration(options);
  EXPECT_FALSE(calibration.Observe(Pose2(0.5, 0.0, 0.1), Pose2(0.4, 0.0, 0.0), true));
  const Pose2 raw(3.0, -1.0, 0.5);
  calibration.Correct(Pose2());
  const Pose2 out = calibration.Correct(raw);
  EXPECT_DOUBLE_EQ(out.x, raw.x);
  EXPECT_DOUBLE_EQ(out.y, raw.y);
  EXPECT_DOUBLE_EQ(out.yaw, raw.yaw);
}

TEST(OdometryCalibrationTest, RejectsUnusableOptions) {
  const auto invalid = [](auto change) {
    OdometryCalibrationOptions options;
    change(&options);
    std::string why;
    return !options.IsValid(&why) && !why.empty();
  };
  EXPECT_TRUE(OdometryCalibrationOptions().IsValid(nullptr));
  EXPECT_TRUE(invalid([](auto* o) { o->forgetting_m = 0.0; }));
  EXPECT_TRUE(invalid([](auto* o) { o->prior_path_m2 = -1.0; }));
  EXPECT_TRUE(invalid([](auto* o) { o->prior_turn_rad2 = NAN; }));
  EXPECT_TRUE(invalid([](auto* o) { o->max_scale_error = 1.0; }));
  EXPECT_TRUE(invalid([](auto* o) { o->max_turn_per_metre = INFINITY; }));
  EXPECT_TRUE(invalid([](auto* o) { o->outlier_m = 0.0; }));
  EXPECT_TRUE(invalid([](auto* o) { o->outlier_rad = -0.1; }));
  EXPECT_TRUE(invalid([](auto* o) { o->max_increment_m = 0.0; }));
}

}  // namespace
}  // namespace hslam::frontend
