#include "frontend/motion_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/testing/test_support.h"

namespace hslam::frontend {
namespace {

using ::hslam::testing::PoseNear;

constexpr int kSamples = 20000;

struct Moments {
  double mean = 0.0;
  double variance = 0.0;
};

Moments MomentsOf(const std::vector<double>& values) {
  Moments m;
  for (const double v : values) m.mean += v;
  m.mean /= values.size();
  for (const double v : values) m.variance += (v - m.mean) * (v - m.mean);
  m.variance /= values.size() - 1;
  return m;
}

OdometryMotionModelOptions NoOdometryNoise() {
  OdometryMotionModelOptions options;
  options.alpha1 = options.alpha2 = options.alpha3 = options.alpha4 = 0.0;
  return options;
}

// Motion of the samples relative to the start pose, by component.
struct RelativeSamples {
  std::vector<double> x, y, yaw, trans;
};

RelativeSamples SampleOdometry(const OdometryMotionModel& model, const Pose2& start,
                               const Pose2& motion, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  RelativeSamples out;
  for (int i = 0; i < kSamples; ++i) {
    const Pose2 relative = Between(start, model.SampleRelative(start, motion, rng));
    out.x.push_back(relative.x);
    out.y.push_back(relative.y);
    out.yaw.push_back(WrapAngle(relative.yaw - motion.yaw));  // stays away from +-pi
    out.trans.push_back(model.Decompose(relative).trans_m);
  }
  return out;
}

TEST(OdometryMotionModelTest, SampleMeanIsTheOdometryMotion) {
  const OdometryMotionModel model;
  const Pose2 start(1.0, 2.0, 0.3);
  const Pose2 motion(1.0, 0.2, 0.3);
  const RelativeSamples s = SampleOdometry(model, start, motion, 7);
  EXPECT_NEAR(MomentsOf(s.x).mean, motion.x, 0.01);
  EXPECT_NEAR(MomentsOf(s.y).mean, motion.y, 0.01);
  EXPECT_NEAR(MomentsOf(s.yaw).mean, 0.0, 0.01);
}

// Table 5.6: var(trans) = alpha3 trans^2 + alpha4 (rot1^2 + rot2^2). The alphas are set so
// that dropping or swapping either term moves the variance by more than 10 %.
TEST(OdometryMotionModelTest, TranslationVarianceFollowsTheAlphas) {
  OdometryMotionModelOptions options;
  options.alpha3 = 0.01;
  options.alpha4 = 0.02;
  const OdometryMotionModel model(options);
  const Pose2 motion(1.0, 0.5, 1.2);
  const OdometryDeltas d = model.Decompose(motion);
  EXPECT_NEAR(d.rot1_rad, std::atan2(0.5, 1.0), 1e-12);
  EXPECT_NEAR(d.trans_m, std::hypot(1.0, 0.5), 1e-12);
  EXPECT_NEAR(d.rot1_rad + d.rot2_rad, 1.2, 1e-12);
  const double expected = options.alpha3 * d.trans_m * d.trans_m +
                          options.alpha4 * (d.rot1_rad * d.rot1_rad + d.rot2_rad * d.rot2_rad);
  const Moments trans = MomentsOf(SampleOdometry(model, Pose2(-2.0, 0.5, -1.0), motion, 11).trans);
  EXPECT_NEAR(trans.mean, d.trans_m, 0.01);
  EXPECT_NEAR(trans.variance, expected, 0.1 * expected);
}

TEST(OdometryMotionModelTest, ZeroNoiseGivesTheOdometryMotion) {
  const OdometryMotionModel model(NoOdometryNoise());
  std::mt19937_64 rng(3);
  const Pose2 start(4.0, -1.0, 2.5);
  for (const Pose2& motion : {Pose2(0.7, -0.2, 0.4), Pose2(-0.5, 0.1, -0.3), Pose2(0, 0, 1.0)}) {
    EXPECT_TRUE(PoseNear(model.SampleRelative(start, motion, rng), start * motion, 1e-12, 1e-12));
  }
}

TEST(OdometryMotionModelTest, RotationInPlace) {
  const OdometryMotionModel model;
  const Pose2 turn(0.0, 0.0, 1.0);
  const OdometryDeltas d = model.Decompose(turn);
  EXPECT_EQ(d.rot1_rad, 0.0);
  EXPECT_EQ(d.trans_m, 0.0);
  EXPECT_DOUBLE_EQ(d.rot2_rad, 1.0);
  // Only rot2 and trans get noise: var(yaw) = alpha1 * 1, var(trans) = alpha4 * 1.
  const RelativeSamples s = SampleOdometry(model, Pose2(1.0, 1.0, -0.5), turn, 5);
  const Moments yaw = MomentsOf(s.yaw);
  EXPECT_NEAR(yaw.mean, 0.0, 0.01);
  EXPECT_NEAR(yaw.variance, model.options().alpha1, 0.1 * model.options().alpha1);
  EXPECT_NEAR(MomentsOf(s.x).mean, 0.0, 0.002);
  EXPECT_NEAR(MomentsOf(s.x).variance, model.options().alpha4, 0.1 * model.options().alpha4);
}

TEST(OdometryMotionModelTest, DrivesBackwardWithoutHalfTurns) {
  const OdometryMotionModel model;
  const OdometryDeltas d = model.Decompose(Pose2(-1.0, -0.1, 0.2));
  EXPECT_NEAR(d.rot1_rad, std::atan2(0.1, 1.0), 1e-12);
  EXPECT_NEAR(d.trans_m, -std::hypot(1.0, 0.1), 1e-12);
  EXPECT_NEAR(d.rot1_rad + d.rot2_rad, 0.2, 1e-12);
  const RelativeSamples s = SampleOdometry(model, Pose2(), Pose2(-1.0, -0.1, 0.2), 9);
  EXPECT_NEAR(MomentsOf(s.x).mean, -1.0, 0.01);
  EXPECT_LT(MomentsOf(s.yaw).variance, 0.01);  // a half turn's noise would be ~0.1 rad^2
}

TEST(OdometryMotionModelTest, LogLikelihoodPeaksAtTheOdometryMotion) {
  const OdometryMotionModel model;
  const Pose2 odom_from(10.0, 5.0, 1.0);
  const Pose2 motion(0.8, 0.1, 0.2);
  const Pose2 odom_to = odom_from * motion;
  const Pose2 from(-3.0, 2.0, -0.4);
  const double best = model.LogLikelihood(from, from * motion, odom_from, odom_to);
  EXPECT_TRUE(std::isfinite(best));
  for (const Pose2& direction : {Pose2(1, 0, 0), Pose2(0, 1, 0), Pose2(0, 0, 1)}) {
    double previous = best;
    for (const double step : {0.02, 0.05, 0.1, 0.2}) {
      const Pose2 off(motion.x + step * direction.x, motion.y + step * direction.y,
                      motion.yaw + step * direction.yaw);
      const double ll = model.LogLikelihood(from, from * off, odom_from, odom_to);
      EXPECT_LT(ll, previous) << "step " << step << " along " << direction;
      previous = ll;
    }
  }
}

TEST(OdometryMotionModelTest, SampleRelativeEqualsSample) {
  const OdometryMotionModel model;
  const Pose2 odom_from(3.0, -1.0, 2.0);
  const Pose2 motion(0.6, -0.15, -0.4);
  const Pose2 odom_to = odom_from * motion;
  const Pose2 pose(0.5, 0.5, -2.9);
  std::mt19937_64 rng_a(42), rng_b(42);
  for (int i = 0; i < 100; ++i) {
    EXPECT_TRUE(PoseNear(model.Sample(pose, odom_from, odom_to, rng_a),
                         model.SampleRelative(pose, motion, rng_b), 1e-9, 1e-9));
  }
}

TEST(OdometryMotionModelTest, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(OdometryMotionModelOptions().IsValid(&why)) << why;
  OdometryMotionModelOptions negative;
  negative.alpha2 = -0.1;
  EXPECT_FALSE(negative.IsValid(&why));
  EXPECT_FALSE(why.empty());
  OdometryMotionModelOptions nan;
  nan.alpha3 = std::nan("");
  EXPECT_FALSE(nan.IsValid(nullptr));
  OdometryMotionModelOptions bad_threshold;
  bad_threshold.min_translation_m = -1.0;
  EXPECT_FALSE(bad_threshold.IsValid(nullptr));
  VelocityMotionModelOptions velocity;
  EXPECT_TRUE(velocity.IsValid(nullptr));
  velocity.alpha6 = -1.0;
  EXPECT_FALSE(velocity.IsValid(&why));
}

VelocityMotionModelOptions NoVelocityNoise() {
  VelocityMotionModelOptions options;
  options.alpha1 = options.alpha2 = options.alpha3 = options.alpha4 = options.alpha5 =
      options.alpha6 = 0.0;
  return options;
}

TEST(VelocityMotionModelTest, QuarterCircle) {
  const VelocityMotionModel model(NoVelocityNoise());
  std::mt19937_64 rng(1);
  EXPECT_TRUE(PoseNear(model.Sample(Pose2(), 1.0, M_PI / 2.0, 1.0, rng),
                       Pose2(2.0 / M_PI, 2.0 / M_PI, M_PI / 2.0), 1e-12, 1e-12));
  // Turning right from another pose: the mirrored arc, rotated into that pose.
  const Pose2 start(1.0, -2.0, 0.7);
  EXPECT_TRUE(PoseNear(model.Sample(start, 1.0, -M_PI / 2.0, 1.0, rng),
                       start * Pose2(2.0 / M_PI, -2.0 / M_PI, -M_PI / 2.0), 1e-12, 1e-12));
}

TEST(VelocityMotionModelTest, StraightLineWithoutTurn) {
  const VelocityMotionModel model(NoVelocityNoise());
  std::mt19937_64 rng(1);
  const Pose2 start(1.0, 1.0, M_PI / 4.0);
  const Pose2 expected(1.0 + std::cos(M_PI / 4.0), 1.0 + std::sin(M_PI / 4.0), M_PI / 4.0);
  EXPECT_TRUE(PoseNear(model.Sample(start, 2.0, 0.0, 0.5, rng), expected, 1e-12, 1e-12));
  EXPECT_TRUE(PoseNear(model.Sample(start, 2.0, 1e-12, 0.5, rng), expected, 1e-9, 1e-9));
  EXPECT_TRUE(PoseNear(model.Sample(start, 2.0, 0.3, 0.0, rng), start, 0.0, 0.0));
}

double PositionSpread(const VelocityMotionModelOptions& options) {
  const VelocityMotionModel model(options);
  std::mt19937_64 rng(17);
  std::vector<double> xs, ys;
  for (int i = 0; i < kSamples; ++i) {
    const Pose2 p = model.Sample(Pose2(), 1.0, 0.5, 1.0, rng);
    xs.push_back(p.x);
    ys.push_back(p.y);
  }
  return std::sqrt(MomentsOf(xs).variance + MomentsOf(ys).variance);
}

TEST(VelocityMotionModelTest, SpreadGrowsWithTheAlphas) {
  VelocityMotionModelOptions small;
  VelocityMotionModelOptions large;
  large.alpha1 = 4.0 * small.alpha1;
  large.alpha2 = 4.0 * small.alpha2;
  large.alpha3 = 4.0 * small.alpha3;
  large.alpha4 = 4.0 * small.alpha4;
  const double spread_zero = PositionSpread(NoVelocityNoise());
  const double spread_small = PositionSpread(small);
  const double spread_large = PositionSpread(large);
  EXPECT_LT(spread_zero, 1e-12);
  EXPECT_GT(spread_small, 0.05);
  // Four times the variances: about twice the spread.
  EXPECT_NEAR(spread_large / spread_small, 2.0, 0.2);
}

}  // namespace
}  // namespace hslam::frontend
