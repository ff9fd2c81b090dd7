#include "frontend/learned_motion_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace hslam::frontend {
namespace {

// Guesses of 1 m steps with forward noise 2 cm, sideways 5 mm and heading 0.01 rad, against
// exact verified motions: the learned sigmas (per √m of Shape = 1.1 m) come out near those.
TEST(LearnedMotionNoiseTest, LearnsEachDirectionsNoise) {
  LearnedMotionNoise noise;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit;
  const Pose2 truth(1.0, 0.0, 0.0);
  const Eigen::Matrix3d exact = Eigen::Vector3d(1e-10, 1e-10, 1e-12).asDiagonal();
  for (int i = 0; i < 2000; ++i)
    noise.Observe(Pose2(1.0 + 0.02 * unit(rng), 0.005 * unit(rng), 0.01 * unit(rng)), truth, exact);
  const Eigen::Vector3d sigmas = noise.Sigmas() * std::sqrt(1.1);
  EXPECT_NEAR(sigmas.x(), 0.02, 0.005);
  EXPECT_NEAR(sigmas.y(), 0.005, 0.0015);
  EXPECT_NEAR(sigmas.z(), 0.01, 0.0025);
  EXPECT_LT(noise.outlier_rate(), 0.01);
  EXPECT_EQ(noise.observations(), 2000);
}

// A verified motion that knows the forward direction less well than the source (a
// corridor's axis) does not judge it; wild residuals there leave the prior alone, while
// the heading still learns. Residuals far outside the noise count as outliers.
TEST(LearnedMotionNoiseTest, BlindDirectionsAreNotJudgedAndOutliersCounted) {
  const LearnedMotionNoiseOptions options;
  LearnedMotionNoise noise(options);
  const Pose2 truth(1.0, 0.0, 0.0);
  const Eigen::Matrix3d corridor = Eigen::Vector3d(100.0, 1e-10, 1e-12).asDiagonal();
  for (int i = 0; i < 200; ++i) noise.Observe(Pose2(3.0, 0.0, 0.0), truth, corridor);
  EXPECT_DOUBLE_EQ(noise.Sigmas().x(), options.prior_sigma_m);
  EXPECT_LT(noise.Sigmas().z(), 0.25 * options.prior_sigma_rad);  // exact headings: it learns
  EXPECT_LT(noise.outlier_rate(), 0.01);  // within the corridor's own uncertainty
  const Eigen::Matrix3d exact = Eigen::Vector3d(1e-10, 1e-10, 1e-12).asDiagonal();
  EXPECT_TRUE(noise.Observe(Pose2(1.0, 0.0, 0.5), truth, exact));
  EXPECT_GT(noise.outlier_rate(), 0.0);
}

TEST(LearnedMotionNoiseTest, InvalidOptionsAreRefused) {
  LearnedMotionNoiseOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why));
  options.prior_sigma_rad = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_FALSE(why.empty());
  options = LearnedMotionNoiseOptions{};
  options.horizon = 1.0;  // below the prior's weight
  EXPECT_FALSE(options.IsValid(&why));
}

}  // namespace
}  // namespace hslam::frontend
