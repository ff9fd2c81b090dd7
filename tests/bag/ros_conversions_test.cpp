#include "bag/ros_conversions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace hslam::bag {
namespace {

RosLaserScan Scan(int beams) {
  RosLaserScan ros;
  ros.angle_min = float(-M_PI / 2);
  ros.angle_increment = float(M_PI / (beams - 1));
  ros.angle_max = float(M_PI / 2);
  ros.range_min = 0.1f;
  ros.range_max = 30.0f;
  ros.ranges.assign(beams, 2.0f);
  return ros;
}

TEST(RosConversionsTest, RangesOutsideTheLimitsAreNoReturns) {
  RosLaserScan ros = Scan(7);
  const float inf = std::numeric_limits<float>::infinity();
  ros.ranges = {std::nanf(""), inf, -inf, 0.05f, 35.0f, 0.0f, 2.5f};
  LaserScan scan;
  std::string why;
  ASSERT_TRUE(ToLaserScan(ros, 12.5, Pose2(0.1, 0.2, 0.3), &scan, &why)) << why;
  EXPECT_TRUE(std::isnan(scan.ranges_m[0]));  // NaN: invalid
  EXPECT_EQ(scan.ranges_m[1], 30.0f);         // +inf: nothing within range, max range
  EXPECT_TRUE(std::isnan(scan.ranges_m[2]));  // -inf: invalid
  EXPECT_TRUE(std::isnan(scan.ranges_m[3]));  // below range_min: invalid
  EXPECT_EQ(scan.ranges_m[4], 35.0f);         // beyond range_max: a max-range return
  EXPECT_TRUE(std::isnan(scan.ranges_m[5]));  // zero: invalid
  EXPECT_EQ(scan.ranges_m[6], 2.5f);
  for (int i = 0; i < 6; ++i) EXPECT_FALSE(scan.IsHit(i)) << i;
  EXPECT_TRUE(scan.IsHit(6));
  EXPECT_EQ(scan.time_s, 12.5);
  EXPECT_EQ(scan.T_robot_laser.x, 0.1);
  EXPECT_EQ(scan.range_min_m, double(0.1f));
  EXPECT_EQ(scan.range_max_m, 30.0);
}

// Float32 angles that round a whole number of steps of pi are that value in double.
TEST(RosConversionsTest, FloatAnglesOfWholeStepsOfPiAreTakenExactly) {
  LaserScan scan;
  std::string why;
  ASSERT_TRUE(ToLaserScan(Scan(181), 0, Pose2(), &scan, &why)) << why;
  EXPECT_EQ(scan.angle_min_rad, -M_PI / 2);
  EXPECT_EQ(scan.angle_increment_rad, M_PI / 180);
  RosLaserScan hokuyo = Scan(1081);  // UTM-30LX: 270 deg in 0.25 deg steps
  hokuyo.angle_min = float(-3 * M_PI / 4);
  hokuyo.angle_max = float(3 * M_PI / 4);
  hokuyo.angle_increment = float(M_PI / 720);
  ASSERT_TRUE(ToLaserScan(hokuyo, 0, Pose2(), &scan, &why)) << why;
  EXPECT_EQ(scan.angle_min_rad, M_PI * -3.0 / 4.0);
  EXPECT_EQ(scan.angle_increment_rad, M_PI / 720);
  RosLaserScan odd = Scan(11);  // no whole step: the float as it is
  odd.angle_min = -1.2345f;
  odd.angle_increment = 0.2469f;
  odd.angle_max = 1.2345f;
  ASSERT_TRUE(ToLaserScan(odd, 0, Pose2(), &scan, &why)) << why;
  EXPECT_EQ(scan.angle_min_rad, double(-1.2345f));
  EXPECT_EQ(scan.angle_increment_rad, double(0.2469f));
  // Found by cdr_fuzzer: a huge start angle is no multiple of a step (no overflow).
  RosLaserScan huge = Scan(3);
  huge.angle_min = -3e38f;
  huge.angle_max = 3e38f;
  huge.angle_increment = 3e38f;
  ASSERT_TRUE(ToLaserScan(huge, 0, Pose2(), &scan, &why)) << why;
  EXPECT_EQ(scan.angle_min_rad, double(-3e38f));
}

TEST(RosConversionsTest, RangesThatDoNotMatchTheAnglesAreAnError) {
  RosLaserScan ros = Scan(37);
  ros.ranges.resize(10);
  LaserScan scan;
  std::string why;
  EXPECT_FALSE(ToLaserScan(ros, 0, Pose2(), &scan, &why));
  EXPECT_NE(why.find("LaserScan has 10 ranges, its angle fields"), std::string::npos) << why;
  EXPECT_NE(why.find("give 37.0"), std::string::npos) << why;
  ros.ranges.resize(36);  // one short: a driver's fence-post convention, accepted
  EXPECT_TRUE(ToLaserScan(ros, 0, Pose2(), &scan, &why)) << why;
  ros.ranges.clear();
  EXPECT_FALSE(ToLaserScan(ros, 0, Pose2(), &scan, &why));
  ros = Scan(37);
  ros.angle_increment = 0.0f;
  EXPECT_FALSE(ToLaserScan(ros, 0, Pose2(), &scan, &why));
  ros = Scan(37);
  ros.range_max = std::nanf("");
  EXPECT_FALSE(ToLaserScan(ros, 0, Pose2(), &scan, &why));
}

TEST(RosConversionsTest, TimeIsTheStampOrTheLogTimeWhenTheStampIsZero) {
  RosHeader header;
  header.stamp_sec = 100;
  header.stamp_nanosec = 250000000;
  EXPECT_EQ(MessageTime(header, 5000000000ull), 100.25);
  EXPECT_EQ(MessageTime(RosHeader(), 5500000000ull), 5.5);
  // The double the decimal text parses to, as a CARMEN log's time.
  header.stamp_sec = 0;
  header.stamp_nanosec = 300000000;
  EXPECT_EQ(MessageTime(header, 0), 0.3);
  header.stamp_sec = 1211;
  header.stamp_nanosec = 720330000;
  EXPECT_EQ(MessageTime(header, 0), 1211.72033);
  EXPECT_EQ(NanosecondsToSeconds(976052857337530000ull), 976052857.33753);
}

TEST(RosConversionsTest, YawOfAQuaternion) {
  for (const double yaw : {0.0, 0.3, -2.0, 3.1, -3.1}) {
    const RosQuaternion q{0, 0, std::sin(yaw / 2), std::cos(yaw / 2)};
    EXPECT_NEAR(q.Yaw(), yaw, 1e-12);
  }
  // Tilted: 90 deg about x then yaw 0.5 about z keeps the heading 0.5.
  const double c = std::cos(0.25), s = std::sin(0.25), h = std::sqrt(0.5);
  const RosQuaternion tilted{c * h, s * h, s * h, c * h};
  EXPECT_NEAR(tilted.Yaw(), 0.5, 1e-12);
  EXPECT_EQ(RosTypeOf("sensor_msgs/msg/LaserScan"), RosType::kLaserScan);
  EXPECT_EQ(RosTypeOf("sensor_msgs/LaserScan"), RosType::kLaserScan);
  EXPECT_EQ(RosTypeOf("tf2_msgs/msg/TFMessage"), RosType::kTfMessage);
  EXPECT_EQ(RosTypeOf("sensor_msgs/msg/PointCloud2"), RosType::kOther);
}

}  // namespace
}  // namespace hslam::bag
