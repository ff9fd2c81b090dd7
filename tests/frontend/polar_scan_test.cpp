#include "frontend/polar_scan.h"

#include <gtest/gtest.h>

namespace hslam::frontend {
namespace {

LaserScan Scan(std::vector<float> ranges) {
  LaserScan scan;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / (ranges.size() - 1);
  scan.range_max_m = 8.0;
  scan.ranges_m = std::move(ranges);
  return scan;
}

TEST(PolarScanTest, MedianFilterRemovesASpike) {
  std::vector<float> ranges(41, 3.0f);
  ranges[20] = 1.0f;  // a mixed pixel
  PolarScan out;
  PreparePolarScan(Scan(ranges), PsmOptions(), &out);
  EXPECT_FLOAT_EQ(out.range_m[20], 3.0f);
  EXPECT_EQ(out.valid_count, 41);
}

TEST(PolarScanTest, SegmentsBreakAtDepthJumpsAndFollowLines) {
  std::vector<float> ranges;
  for (int i = 0; i < 20; ++i) ranges.push_back(2.0f);
  for (int i = 0; i < 20; ++i) ranges.push_back(5.0f);  // a jump of 3 m: new segment
  // A slanted surface: steps of 0.3 m, beyond the jump threshold but on a line.
  for (int i = 0; i < 10; ++i) ranges.push_back(1.0f + 0.3f * i);
  PolarScan out;
  PsmOptions options;
  options.median_window = 1;
  PreparePolarScan(Scan(ranges), options, &out);
  EXPECT_EQ(out.segment[0], out.segment[19]);
  EXPECT_NE(out.segment[19], out.segment[20]);
  EXPECT_EQ(out.segment[20], out.segment[39]);
  EXPECT_NE(out.segment[39], out.segment[40]);
  EXPECT_EQ(out.segment[42], out.segment[49]);  // linear extrapolation keeps the slope
}

TEST(PolarScanTest, FarInvalidAndIsolatedPointsAreNotUsable) {
  std::vector<float> ranges(30, 8.0f);  // max-range returns
  ranges[10] = std::numeric_limits<float>::quiet_NaN();
  for (int i = 15; i < 25; ++i) ranges[i] = 2.0f;
  ranges[5] = 3.0f;  // isolated among max-range returns: dropped by the median
  PolarScan out;
  PreparePolarScan(Scan(ranges), PsmOptions(), &out);
  EXPECT_FALSE(out.IsValid(5));
  EXPECT_FALSE(out.IsValid(10));
  EXPECT_FALSE(out.IsValid(0));
  EXPECT_TRUE(out.IsValid(20));
  EXPECT_EQ(out.valid_count, 10);  // the median of 5 keeps a block of 10 whole
  // Cartesian points in the laser frame.
  const double bearing = -M_PI / 2 + 20 * M_PI / 29;
  EXPECT_NEAR(out.x_m[20], 2.0 * std::cos(bearing), 1e-5);
  EXPECT_NEAR(out.y_m[20], 2.0 * std::sin(bearing), 1e-5);
}

TEST(PolarScanTest, RangeLimitsApply) {
  std::vector<float> ranges(21, 0.05f);
  for (int i = 10; i < 21; ++i) ranges[i] = 7.0f;
  PsmOptions options;
  options.max_range_m = 6.0;
  PolarScan out;
  PreparePolarScan(Scan(ranges), options, &out);
  EXPECT_EQ(out.valid_count, 0);  // 0.05 m is below min_range_m, 7 m beyond max_range_m
}

}  // namespace
}  // namespace hslam::frontend
