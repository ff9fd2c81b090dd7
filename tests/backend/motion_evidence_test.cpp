// The motion sources' noise learned from their disagreement with verified matches: a noisy
// source must be weighed out, a precise one in, and a source that fails now and then must
// show it in its outlier rate.
#include "backend/motion_evidence.h"

#include <gtest/gtest.h>

#include <random>

namespace hslam::backend {
namespace {

constexpr int kTrack = static_cast<int>(MotionSource::kTrack);
constexpr int kFilter = static_cast<int>(MotionSource::kFilter);
constexpr int kOdometry = static_cast<int>(MotionSource::kOdometry);

TEST(MotionEvidenceTest, LearnsWhichSourceIsNoisyPerDirection) {
  MotionEvidence evidence;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const Pose2 truth(1.0, 0.0, 0.05);
    MotionEvidence::Guesses guesses;
    // The track: 1 mm and 0.05 degrees; the odometry: 5 cm sideways and 2 degrees.
    guesses[kTrack] = Pose2(1.0 + 0.001 * unit(rng), 0.001 * unit(rng), 0.05 + 0.001 * unit(rng));
    guesses[kOdometry] = Pose2(1.0 + 0.005 * unit(rng), 0.05 * unit(rng), 0.05 + 0.035 * unit(rng));
    evidence.Observe(guesses,
                     MotionEstimate{truth, Eigen::Vector3d(1e-8, 1e-8, 1e-10).asDiagonal()});
  }
  const Eigen::Vector3d track = evidence.Sigmas(MotionSource::kTrack);
  const Eigen::Vector3d odometry = evidence.Sigmas(MotionSource::kOdometry);
  // Per √(1.15 m) of motion and turn: sigma / 1.07.
  EXPECT_NEAR(odometry.y(), 0.05 / std::sqrt(1.15), 0.01);
  EXPECT_NEAR(odometry.z(), 0.035 / std::sqrt(1.15), 0.008);
  EXPECT_LT(track.z(), 0.2 * odometry.z());
  EXPECT_LT(track.y(), 0.2 * odometry.y());
  // The fusion follows the precise source.
  MotionEvidence::Guesses guesses;
  guesses[kTrack] = Pose2(1.0, 0.0, 0.05);
  guesses[kOdometry] = Pose2(1.0, 0.05, 0.08);
  const std::optional<MotionEstimate> fused = evidence.Fuse(guesses);
  ASSERT_TRUE(fused.has_value());
  EXPECT_NEAR(fused->motion.y, 0.0, 0.005);
  EXPECT_NEAR(fused->motion.yaw, 0.05, 0.003);
}

TEST(MotionEvidenceTest, DisagreementAndOutlierRate) {
  MotionEvidence evidence;
  const Pose2 truth(1.0, 0.0, 0.0);
  // The filter is right 9 times in 10 and 10 degrees off the 10th.
  for (int i = 0; i < 200; ++i) {
    MotionEvidence::Guesses guesses;
    guesses[kTrack] = truth;
    guesses[kFilter] = i % 10 == 0 ? Pose2(1.0, 0.0, 0.17) : truth;
    evidence.Observe(guesses,
                     MotionEstimate{truth, Eigen::Vector3d(1e-6, 1e-6, 1e-8).asDiagonal()});
  }
  // Under 0.1: each outlier inflates the filter's learned noise, so the next one is less far
  // out in its terms.
  EXPECT_GT(evidence.OutlierRate(MotionSource::kFilter), 0.02);
  EXPECT_LT(evidence.OutlierRate(MotionSource::kFilter), 0.12);
  EXPECT_LT(evidence.OutlierRate(MotionSource::kTrack), 0.01);
  MotionEvidence::Guesses guesses;
  guesses[kTrack] = truth;
  guesses[kFilter] = truth;
  EXPECT_TRUE(evidence.Agree(guesses));
  guesses[kFilter] = Pose2(1.0, 0.0, 0.3);
  EXPECT_FALSE(evidence.Agree(guesses));
  // No guess: no fusion.
  EXPECT_FALSE(evidence.Fuse(MotionEvidence::Guesses{}).has_value());
}

TEST(MotionEvidenceTest, InvalidOptionsAreRefused) {
  MotionEvidenceOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why));
  options.noise.horizon = 1.0;  // below the prior's weight
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_FALSE(why.empty());
}

}  // namespace
}  // namespace hslam::backend
