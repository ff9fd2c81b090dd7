#include "core/pose2.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::PoseNear;

constexpr double kTol = 1e-12;

Pose2 RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> xy(-50.0, 50.0);
  std::uniform_real_distribution<double> yaw(-10.0, 10.0);  // also exercises wrapping
  return Pose2(xy(rng), xy(rng), yaw(rng));
}

TEST(WrapAngleTest, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapAngle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(WrapAngle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(WrapAngle(-M_PI), M_PI);
  EXPECT_NEAR(WrapAngle(3.0 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(-3.0 * M_PI / 2.0), M_PI / 2.0, 1e-12);
  EXPECT_NEAR(WrapAngle(2.0 * M_PI + 0.1), 0.1, 1e-12);
  for (double a = -40.0; a < 40.0; a += 0.37) {
    const double w = WrapAngle(a);
    EXPECT_GT(w, -M_PI);
    EXPECT_LE(w, M_PI);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-9);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-9);
  }
}

TEST(Pose2Test, ComposesKnownMotion) {
  const Pose2 a(1.0, 2.0, M_PI / 2.0);
  const Pose2 b(3.0, 0.5, 0.25);
  // b's x axis maps to a's y axis: (1 - 0.5, 2 + 3).
  EXPECT_TRUE(PoseNear(a * b, Pose2(0.5, 5.0, M_PI / 2.0 + 0.25), kTol, kTol));
  const Eigen::Vector2d p = a * Eigen::Vector2d(1.0, 0.0);
  EXPECT_NEAR(p.x(), 1.0, kTol);
  EXPECT_NEAR(p.y(), 3.0, kTol);
}

TEST(Pose2Test, GroupIdentitiesHoldForRandomPoses) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 1000; ++trial) {
    const Pose2 a = RandomPose(rng), b = RandomPose(rng), c = RandomPose(rng);
    EXPECT_TRUE(PoseNear(a * a.Inverse(), Pose2::Identity(), 1e-9, 1e-12));
    EXPECT_TRUE(PoseNear(a.Inverse() * a, Pose2::Identity(), 1e-9, 1e-12));
    EXPECT_TRUE(PoseNear(a * Pose2::Identity(), a, 1e-12, 1e-12));
    EXPECT_TRUE(PoseNear((a * b) * c, a * (b * c), 1e-9, 1e-12));
    EXPECT_TRUE(PoseNear((a * b).Inverse(), b.Inverse() * a.Inverse(), 1e-9, 1e-12));
    EXPECT_TRUE(PoseNear(a * Between(a, b), b, 1e-9, 1e-12));
    EXPECT_TRUE(PoseNear(a.Inverse().Inverse(), a, 1e-9, 1e-12));
    // Points: (a * b) * p == a * (b * p).
    const Eigen::Vector2d p(0.3 * trial, -1.7);
    EXPECT_LT(((a * b) * p - a * (b * p)).norm(), 1e-9);
  }
}

TEST(Pose2Test, YawAlwaysWrapped) {
  const Pose2 a(0.0, 0.0, 3.0);
  const Pose2 sum = a * a;
  EXPECT_NEAR(sum.yaw, 6.0 - 2.0 * M_PI, 1e-12);
}

TEST(Pose2Test, InterpolatesAlongShorterArc) {
  const Pose2 a(0.0, 0.0, M_PI - 0.1);
  const Pose2 b(2.0, 4.0, -M_PI + 0.1);
  const Pose2 mid = Interpolate(a, b, 0.5);
  EXPECT_NEAR(mid.x, 1.0, kTol);
  EXPECT_NEAR(mid.y, 2.0, kTol);
  EXPECT_NEAR(std::abs(mid.yaw), M_PI, 1e-12);
  EXPECT_TRUE(PoseNear(Interpolate(a, b, 0.0), a, kTol, kTol));
  EXPECT_TRUE(PoseNear(Interpolate(a, b, 1.0), b, kTol, 1e-12));
}

}  // namespace
}  // namespace hslam
