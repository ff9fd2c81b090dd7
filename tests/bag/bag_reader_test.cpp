// ReadBagLog / ScanBagLog on the fixtures of tests/fixtures/bag/generate.js: the values
// checked here are the ones that script writes.
#include "bag/bag_reader.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hslam::bag {
namespace {

std::string Fixture(const std::string& name) {
  return std::string(HSLAM_BAG_FIXTURE_DIR) + "/" + name;
}

Status Read(const std::string& name, SensorLog* log, const BagReaderOptions& options = {}) {
  return ReadBagLog(Fixture(name), options, log);
}

// Error messages are one line that starts with the file.
void ExpectError(const Status& status, const std::string& name, const std::string& needle) {
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_EQ(status.message().rfind(Fixture(name) + ": ", 0), 0u) << status.message();
  EXPECT_EQ(status.message().find('\n'), std::string::npos);
  EXPECT_NE(status.message().find(needle), std::string::npos) << status.message();
}

void ExpectBasicLog(const SensorLog& log) {
  ASSERT_EQ(log.scans.size(), 10u);
  ASSERT_EQ(log.odometry.size(), 10u);
  ASSERT_EQ(log.imu.size(), 20u);
  EXPECT_EQ(log.events.size(), 40u);
  EXPECT_EQ(log.reordered_messages, 0);
  EXPECT_EQ(log.message_counts.at("/scan"), 10);
  EXPECT_EQ(log.message_counts.at("/imu"), 20);
  EXPECT_EQ(log.message_counts.at("/tf_static"), 1);
  for (int i = 0; i < 10; ++i) {
    const LaserScan& scan = log.scans[i];
    // Scan 3's stamp is zero: its time is its log time, 5 ms after the stamp it would have.
    EXPECT_NEAR(scan.time_s, i == 3 ? 100.305 : 100.0 + 0.1 * i, 1e-9) << i;
    ASSERT_EQ(scan.size(), 37);
    EXPECT_EQ(scan.angle_min_rad, -M_PI / 2);
    EXPECT_EQ(scan.angle_increment_rad, M_PI / 36);
    EXPECT_EQ(scan.range_min_m, double(0.1f));
    EXPECT_EQ(scan.range_max_m, 30.0);
    // base_link <- laser_mount (x 0.1) <- laser (x 0.05, y 0.02, yaw 0.1).
    EXPECT_NEAR(scan.T_robot_laser.x, 0.15, 1e-12);
    EXPECT_NEAR(scan.T_robot_laser.y, 0.02, 1e-12);
    EXPECT_NEAR(scan.T_robot_laser.yaw, 0.1, 1e-12);
    EXPECT_TRUE(std::isnan(scan.ranges_m[0]));  // NaN
    EXPECT_EQ(scan.ranges_m[1], 30.0f);         // +inf: max range
    EXPECT_TRUE(std::isnan(scan.ranges_m[2]));  // -inf
    EXPECT_TRUE(std::isnan(scan.ranges_m[3]));  // 0.05 < range_min
    EXPECT_EQ(scan.ranges_m[4], 35.0f);         // beyond range_max, kept: no hit
    EXPECT_TRUE(std::isnan(scan.ranges_m[5]));  // 0
    for (int k = 6; k < 37; ++k) EXPECT_EQ(scan.ranges_m[k], float(1 + 0.25 * k + 0.01 * i));
    const OdometryReading& odometry = log.odometry[i];
    EXPECT_NEAR(odometry.time_s, 100.0 + 0.1 * i, 1e-9);
    EXPECT_NEAR(odometry.pose.x, 0.5 * i, 1e-12);
    EXPECT_NEAR(odometry.pose.y, 0.1 * i, 1e-12);
    EXPECT_NEAR(odometry.pose.yaw, 0.05 * i, 1e-12);
    EXPECT_NEAR(odometry.tv_mps, 0.2 * i, 1e-12);
    EXPECT_NEAR(odometry.rv_radps, -0.01 * i, 1e-12);
  }
  for (int j = 0; j < 20; ++j) {
    const ImuReading& imu = log.imu[j];
    EXPECT_NEAR(imu.time_s, 100.0 + 0.05 * j, 1e-9);
    EXPECT_NEAR(imu.gyro_z_radps, 0.001 * j, 1e-12);
    EXPECT_NEAR(imu.accel_x_mps2, 0.1 * j, 1e-12);
    EXPECT_NEAR(imu.accel_y_mps2, -0.2 * j, 1e-12);
  }
}

TEST(BagReaderTest, ReadsScansOdometryAndImuOfEachCompression) {
  for (const char* name : {"basic.mcap", "basic_lz4.mcap", "basic_zstd.mcap"}) {
    SCOPED_TRACE(name);
    SensorLog log;
    const Status status = Read(name, &log);
    ASSERT_TRUE(status.ok()) << status.message();
    ExpectBasicLog(log);
    EXPECT_TRUE(log.warnings.empty());
  }
}

// The stream sees the same messages as the whole read, in file order, and keeps none.
TEST(BagReaderTest, ScanBagLogVisitsWhatReadBagLogReads) {
  SensorLog log, summary;
  ASSERT_TRUE(Read("basic_lz4.mcap", &log).ok());
  std::vector<LaserScan> scans;
  int odometry = 0, imu = 0;
  CarmenVisitor visit;
  visit.scan = [&](const LaserScan& scan) { scans.push_back(scan); };
  visit.odometry = [&](const OdometryReading&) { ++odometry; };
  visit.imu = [&](const ImuReading&) { ++imu; };
  BagContents contents;
  ASSERT_TRUE(ScanBagLog(Fixture("basic_lz4.mcap"), {}, visit, &summary, &contents).ok());
  EXPECT_TRUE(summary.scans.empty());
  EXPECT_EQ(summary.message_counts, log.message_counts);
  ASSERT_EQ(scans.size(), log.scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    EXPECT_EQ(scans[i].time_s, log.scans[i].time_s);
    EXPECT_EQ(scans[i].ranges_m.size(), log.scans[i].ranges_m.size());
  }
  EXPECT_EQ(odometry, 10);
  EXPECT_EQ(imu, 20);
  EXPECT_EQ(contents.scan_topic, "/scan");
  EXPECT_EQ(contents.odom_topic, "/odom");
  EXPECT_EQ(contents.imu_topic, "/imu");
  EXPECT_EQ(contents.laser_frame, "laser");
  EXPECT_TRUE(contents.mount_from_tf);
}

TEST(BagReaderTest, ListsTopicsWithCountsRatesAndFrames) {
  BagContents contents;
  ASSERT_TRUE(ListBagTopics(Fixture("basic.mcap"), {}, &contents).ok());
  ASSERT_EQ(contents.topics.size(), 4u);
  const BagTopic* scan = contents.Find("/scan");
  ASSERT_NE(scan, nullptr);
  EXPECT_EQ(scan->type, "sensor_msgs/msg/LaserScan");
  EXPECT_EQ(scan->message_encoding, "cdr");
  EXPECT_EQ(scan->count, 10);
  EXPECT_NEAR(scan->RateHz(), 10.0, 1e-6);
  EXPECT_EQ(scan->frame_ids, std::vector<std::string>{"laser"});
  EXPECT_EQ(contents.Find("/odom")->frame_ids, std::vector<std::string>{"odom"});
  EXPECT_EQ(contents.Find("/tf_static")->frame_ids,
            (std::vector<std::string>{"base_link -> laser_mount", "laser_mount -> laser"}));
  EXPECT_NEAR(contents.Find("/imu")->RateHz(), 20.0, 1e-6);
}

TEST(BagReaderTest, TwoLaserTopicsNeedAChoiceAndTheErrorListsThem) {
  SensorLog log;
  ExpectError(Read("two_scan_topics.mcap", &log), "two_scan_topics.mcap",
              "2 sensor_msgs/msg/LaserScan topics (/scan_front, /scan_rear): choose one with "
              "--scan-topic");
  BagReaderOptions options;
  options.scan_topic = "/scan_rear";
  const Status status = Read("two_scan_topics.mcap", &log, options);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(log.scans.size(), 5u);
  EXPECT_EQ(log.scans[0].size(), 19);
  EXPECT_EQ(log.scans[0].angle_increment_rad, M_PI / 18);
  EXPECT_NEAR(log.scans[0].T_robot_laser.x, -0.2, 1e-12);
  EXPECT_NEAR(std::abs(log.scans[0].T_robot_laser.yaw), M_PI, 1e-12);
  EXPECT_TRUE(log.odometry.empty());
  options.scan_topic = "/scan";
  ExpectError(Read("two_scan_topics.mcap", &log, options), "two_scan_topics.mcap",
              "no topic /scan (sensor_msgs/msg/LaserScan topics: /scan_front, /scan_rear)");
}

TEST(BagReaderTest, WithoutAnOdometryTopicOdomToBaseLinkOnTfIsTheOdometry) {
  SensorLog log;
  const Status status = Read("tf_odometry.mcap", &log);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(log.scans.size(), 8u);
  ASSERT_EQ(log.odometry.size(), 8u);  // map -> odom is not odometry
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(log.odometry[i].time_s, 100.0 + 0.1 * i, 1e-9);
    EXPECT_NEAR(log.odometry[i].pose.x, 0.3 * i, 1e-12);
    EXPECT_NEAR(log.odometry[i].pose.y, -0.1 * i, 1e-12);
    EXPECT_NEAR(log.odometry[i].pose.yaw, 0.02 * i, 1e-12);
  }
  BagReaderOptions options;
  options.odom_topic = "none";
  ASSERT_TRUE(Read("tf_odometry.mcap", &log, options).ok());
  EXPECT_TRUE(log.odometry.empty());
  options = BagReaderOptions();
  options.odom_frame = "map";  // map -> base_link is not on /tf
  ASSERT_TRUE(Read("tf_odometry.mcap", &log, options).ok());
  EXPECT_TRUE(log.odometry.empty());
}

TEST(BagReaderTest, ALaserWithoutATransformToTheBaseIsAnErrorSayingHowToGiveIt) {
  SensorLog log;
  BagReaderOptions options;
  options.base_frame = "robot";
  ExpectError(Read("basic.mcap", &log, options), "basic.mcap",
              "no transform robot <- laser (the scans' frame) on /tf_static or /tf");
  options.laser_mount = Pose2(0.3, 0.0, 0.0);
  ASSERT_TRUE(Read("basic.mcap", &log, options).ok());
  EXPECT_EQ(log.scans[0].T_robot_laser.x, 0.3);
  options.base_frame = "";
  EXPECT_EQ(Read("basic.mcap", &log, options).message(), "bag options: base_frame is empty");
  options = BagReaderOptions();
  options.base_frame = "laser_mount";  // the mounting from the intermediate frame
  ASSERT_TRUE(Read("basic.mcap", &log, options).ok());
  EXPECT_NEAR(log.scans[0].T_robot_laser.x, 0.05, 1e-12);
}

TEST(BagReaderTest, ATruncatedBagReadsItsWholeRecordsWithAWarning) {
  SensorLog log;
  const Status status = Read("truncated.mcap", &log);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(log.scans.size(), 5u);
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("truncated at byte"), std::string::npos) << log.warnings[0];
}

TEST(BagReaderTest, BadInputIsAOneLineErrorNamingTheFileAndTheRecord) {
  SensorLog log;
  ExpectError(Read("wrong_type.mcap", &log), "wrong_type.mcap",
              "no sensor_msgs/msg/LaserScan topic (topics: /scan sensor_msgs/msg/Imu)");
  BagReaderOptions options;
  options.scan_topic = "/scan";
  ExpectError(Read("wrong_type.mcap", &log, options), "wrong_type.mcap",
              "topic /scan has type sensor_msgs/msg/Imu, not sensor_msgs/msg/LaserScan");
  ExpectError(Read("bad_ranges.mcap", &log), "bad_ranges.mcap",
              "of the chunk at byte 47 on /scan: LaserScan has 10 ranges, its angle fields");
  ExpectError(Read("cdr_overrun.mcap", &log), "cdr_overrun.mcap",
              "on /scan: CDR overrun reading ranges: 37 elements of 4 bytes");
  ExpectError(Read("unknown_compression.mcap", &log), "unknown_compression.mcap",
              "byte 47: chunk compression 'brotli' is not supported");
  options = BagReaderOptions();
  options.imu_topic = "/odom";
  ExpectError(Read("basic.mcap", &log, options), "basic.mcap",
              "topic /odom has type nav_msgs/msg/Odometry, not sensor_msgs/msg/Imu");
}

}  // namespace
}  // namespace hslam::bag
