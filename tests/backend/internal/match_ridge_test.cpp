#include "backend/internal/match_ridge.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hslam::backend::internal {
namespace {

constexpr double kMin = 0.3;

TEST(ClassifyRidgeTest, NoReachIsAPeak) {
  RidgeReach reach{};
  reach.fill(0.2);
  EXPECT_EQ(ClassifyRidge(reach, kMin).shape, Ridge::Shape::kPeak);
}

TEST(ClassifyRidgeTest, OneDirectionAndItsNeighboursIsACorridorAlongTheLongest) {
  RidgeReach reach{};
  reach[4] = 0.5;
  reach[5] = 1.8;
  reach[6] = 0.4;
  reach[7] = 0.3;  // two steps from the longest: still the same corridor
  const Ridge ridge = ClassifyRidge(reach, kMin);
  EXPECT_EQ(ridge.shape, Ridge::Shape::kCorridor);
  EXPECT_NEAR(ridge.direction_rad, M_PI * 5 / kRidgeDirections, 1e-12);
}

TEST(ClassifyRidgeTest, NeighboursWrapAroundTheHalfTurn) {
  // Direction 15 is 11.25 degrees short of a half turn: next to direction 0.
  RidgeReach reach{};
  reach[0] = 2.0;
  reach[15] = 1.0;
  reach[14] = 0.5;
  const Ridge ridge = ClassifyRidge(reach, kMin);
  EXPECT_EQ(ridge.shape, Ridge::Shape::kCorridor);
  EXPECT_NEAR(ridge.direction_rad, 0.0, 1e-12);
}

TEST(ClassifyRidgeTest, ReachInDirectionsFarApartIsAmbiguous) {
  RidgeReach reach{};
  reach[0] = 2.0;
  reach[8] = 0.3;  // across the corridor: no single direction
  EXPECT_EQ(ClassifyRidge(reach, kMin).shape, Ridge::Shape::kAmbiguous);
  reach[8] = 0.0;
  reach[3] = 0.35;  // three steps (34 degrees) off
  EXPECT_EQ(ClassifyRidge(reach, kMin).shape, Ridge::Shape::kAmbiguous);
}

}  // namespace
}  // namespace hslam::backend::internal
