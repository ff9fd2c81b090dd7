#include "core/carmen_writer.h"

#include <gtest/gtest.h>

#include "core/carmen_reader.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

LaserScan MakeScan(int beams, double angle_min, double increment, double time_s) {
  LaserScan scan;
  scan.time_s = time_s;
  scan.angle_min_rad = angle_min;
  scan.angle_increment_rad = increment;
  scan.range_max_m = 30.0;
  scan.odom_pose = Pose2(time_s, 0.5, 0.1 * time_s);
  for (int i = 0; i < beams; ++i) scan.ranges_m.push_back(1.0f + 0.001f * i);
  return scan;
}

void ExpectSameLog(const SensorLog& a, const SensorLog& b) {
  ASSERT_EQ(a.scans.size(), b.scans.size());
  ASSERT_EQ(a.odometry.size(), b.odometry.size());
  ASSERT_EQ(a.imu.size(), b.imu.size());
  for (size_t i = 0; i < a.scans.size(); ++i) {
    const LaserScan& x = a.scans[i];
    const LaserScan& y = b.scans[i];
    EXPECT_NEAR(x.time_s, y.time_s, 1e-6);
    EXPECT_EQ(x.sensor_id, y.sensor_id);
    EXPECT_NEAR(x.angle_min_rad, y.angle_min_rad, 1e-8);
    EXPECT_NEAR(x.angle_increment_rad, y.angle_increment_rad, 1e-8);
    EXPECT_NEAR(x.range_max_m, y.range_max_m, 2e-3);
    EXPECT_TRUE(testing::PoseNear(x.T_robot_laser, y.T_robot_laser, 1e-5, 1e-5));
    ASSERT_EQ(x.odom_pose.has_value(), y.odom_pose.has_value());
    if (x.odom_pose) {
      EXPECT_TRUE(testing::PoseNear(*x.odom_pose, *y.odom_pose, 1e-6, 1e-6));
    }
    ASSERT_EQ(x.size(), y.size());
    for (int k = 0; k < x.size(); ++k) {
      if (std::isnan(x.ranges_m[k])) {
        EXPECT_TRUE(std::isnan(y.ranges_m[k]));
      } else {
        EXPECT_NEAR(x.ranges_m[k], y.ranges_m[k], 5e-4);
      }
    }
  }
  for (size_t i = 0; i < a.odometry.size(); ++i) {
    EXPECT_NEAR(a.odometry[i].time_s, b.odometry[i].time_s, 1e-6);
    EXPECT_TRUE(testing::PoseNear(a.odometry[i].pose, b.odometry[i].pose, 1e-6, 1e-6));
    EXPECT_NEAR(a.odometry[i].tv_mps, b.odometry[i].tv_mps, 1e-6);
  }
  for (size_t i = 0; i < a.imu.size(); ++i) {
    EXPECT_NEAR(a.imu[i].gyro_z_radps, b.imu[i].gyro_z_radps, 1e-9);
    EXPECT_NEAR(a.imu[i].accel_x_mps2, b.imu[i].accel_x_mps2, 1e-9);
    EXPECT_NEAR(a.imu[i].accel_y_mps2, b.imu[i].accel_y_mps2, 1e-9);
  }
}

TEST(CarmenWriterTest, RoundTripOfLegacyAndWideLasersOdometryAndImu) {
  SensorLog log;
  // A 181-beam 180-degree front laser goes out as FLASER, with its mounting as PARAM.
  for (int i = 0; i < 3; ++i) {
    LaserScan scan = MakeScan(181, -M_PI / 2, M_PI / 180, 1.0 + i);
    scan.T_robot_laser = Pose2(0.12, 0.0, 0.0);
    scan.range_max_m = 8.0;
    scan.ranges_m[3] = std::numeric_limits<float>::quiet_NaN();
    scan.ranges_m[4] = 8.0f;  // max-range return
    log.scans.push_back(scan);
  }
  for (int i = 0; i < 5; ++i) log.odometry.push_back({0.5 + i, Pose2(i, -i, 0.2 * i), 0.3, -0.1});
  for (int i = 0; i < 4; ++i) log.imu.push_back({0.25 + i, 0.01 * i, -0.2, 0.3});
  log.BuildEventStream();

  testing::TemporaryDirectory dir;
  ASSERT_TRUE(WriteCarmenLog(dir.File("out.clf"), log).ok());
  SensorLog read;
  const Status status = ReadCarmenLog(dir.File("out.clf"), {}, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(read.skipped_lines, 0);
  EXPECT_EQ(read.message_counts.at("FLASER"), 3);
  ExpectSameLog(log, read);
  EXPECT_FALSE(read.scans[0].IsHit(4));

  // A 270-degree, 1081-beam laser (UTM-30LX) cannot be a FLASER: ROBOTLASER1 keeps it.
  SensorLog wide;
  for (int i = 0; i < 2; ++i) {
    LaserScan scan = MakeScan(1081, -0.75 * M_PI, 1.5 * M_PI / 1080, 2.0 + i);
    scan.T_robot_laser = Pose2(0.2, -0.05, 0.1);
    wide.scans.push_back(scan);
  }
  wide.BuildEventStream();
  ASSERT_TRUE(WriteCarmenLog(dir.File("wide.clf"), wide).ok());
  ASSERT_TRUE(ReadCarmenLog(dir.File("wide.clf"), {}, &read).ok());
  EXPECT_EQ(read.message_counts.at("ROBOTLASER1"), 2);
  EXPECT_TRUE(read.odometry_from_scans);  // the reader takes odometry from the laser lines
  read.odometry.clear();
  ExpectSameLog(wide, read);
}

TEST(CarmenWriterTest, SameLogGivesIdenticalText) {
  SensorLog log;
  log.scans.push_back(MakeScan(181, -M_PI / 2, M_PI / 180, 1.0));
  log.BuildEventStream();
  EXPECT_EQ(FormatCarmenLog(log), FormatCarmenLog(log));
}

}  // namespace
}  // namespace hslam
