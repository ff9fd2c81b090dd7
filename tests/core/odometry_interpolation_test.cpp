#include "core/odometry_interpolation.h"

#include <gtest/gtest.h>

#include <vector>

namespace hslam {
namespace {

OdometryReading Reading(double t, double x, double yaw) { return {t, Pose2(x, 0.5 * x, yaw)}; }

LaserScan ScanAt(double t) {
  LaserScan scan;
  scan.time_s = t;
  return scan;
}

// The stream gives every scan what the whole list gives it, as long as a later reading
// came before the scan (a replayed log: readings and scans in time order), including a
// reading at exactly a scan's time and two scans at one time; a scan's own pose wins.
TEST(StreamOdometryTest, MatchesTheWholeListInTimeOrder) {
  const std::vector<OdometryReading> all = {Reading(0.0, 0.0, 0.0), Reading(1.0, 1.0, 0.1),
                                            Reading(2.0, 2.0, 0.3), Reading(3.0, 2.5, 0.2),
                                            Reading(4.0, 4.0, -0.1)};
  const std::vector<double> scan_times = {0.5, 1.0, 1.0, 2.5, 3.0, 3.7};
  StreamOdometry stream;
  std::size_t next = 0;
  for (const double t : scan_times) {
    // Every reading up to the first one after the scan has come.
    while (next < all.size() && (next == 0 || all[next - 1].time_s <= t)) stream.Add(all[next++]);
    const std::optional<Pose2> pose = stream.At(ScanAt(t));
    ASSERT_TRUE(pose.has_value());
    const Pose2 expected = OdometryAt(all, t);
    EXPECT_EQ(pose->x, expected.x) << t;
    EXPECT_EQ(pose->y, expected.y) << t;
    EXPECT_EQ(pose->yaw, expected.yaw) << t;
  }
  LaserScan carried = ScanAt(3.8);
  carried.odom_pose = Pose2(9.0, 9.0, 1.0);
  EXPECT_EQ(stream.At(carried)->x, 9.0);
}

// Live: no reading after the scan yet, so the last one holds; none at all, no pose.
TEST(StreamOdometryTest, HoldsTheLastReadingAndIsEmptyWithoutAny) {
  StreamOdometry stream;
  EXPECT_FALSE(stream.At(ScanAt(1.0)).has_value());
  stream.Add(Reading(0.0, 0.0, 0.0));
  stream.Add(Reading(1.0, 1.0, 0.2));
  const std::optional<Pose2> pose = stream.At(ScanAt(1.5));
  ASSERT_TRUE(pose.has_value());
  EXPECT_DOUBLE_EQ(pose->x, 1.0);
  EXPECT_DOUBLE_EQ(pose->yaw, 0.2);
}

}  // namespace
}  // namespace hslam
