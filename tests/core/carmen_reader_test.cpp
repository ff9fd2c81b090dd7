#include "core/carmen_reader.h"

#include <bzlib.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include "tests/testing/log_messages.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::TemporaryDirectory;
using testing::WriteTextFile;

std::string Flaser(int beams, const std::string& range, double time_s,
                   const std::string& pose = "1.0 2.0 0.5 1.0 2.0 0.5") {
  std::string line = "FLASER " + std::to_string(beams);
  for (int i = 0; i < beams; ++i) line += " " + range;
  return line + " " + pose + " " + std::to_string(time_s) + " host 0.0\n";
}

std::string Odom(double x, double time_s) {
  return "ODOM " + std::to_string(x) + " 0 0 0.1 0 0 " + std::to_string(time_s) + " host 0\n";
}

SensorLog ReadOk(const std::string& path, CarmenReaderOptions options = {}) {
  SensorLog log;
  const Status status = ReadCarmenLog(path, options, &log);
  EXPECT_TRUE(status.ok()) << status.message();
  return log;
}

TEST(CarmenReaderTest, ReadsFlaserOdomAndParamsInTimeOrder) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"), "# header\nPARAM robot_frontlaser_offset 0.1 host 0\n" +
                                       Odom(0.0, 10.0) + Flaser(181, "2.5", 10.05) +
                                       Odom(0.1, 10.1) + Flaser(181, "2.5", 10.15));
  const SensorLog log = ReadOk(dir.File("a.clf"));
  ASSERT_EQ(log.scans.size(), 2u);
  ASSERT_EQ(log.odometry.size(), 2u);
  EXPECT_FALSE(log.odometry_from_scans);
  const LaserScan& scan = log.scans[0];
  EXPECT_EQ(scan.size(), 181);
  EXPECT_NEAR(scan.angle_min_rad, -M_PI / 2, 1e-12);
  EXPECT_NEAR(scan.Bearing(180), M_PI / 2, 1e-12);  // 181 beams cover both ends
  EXPECT_NEAR(scan.T_robot_laser.x, 0.1, 1e-12);
  ASSERT_TRUE(scan.odom_pose.has_value());
  EXPECT_NEAR(scan.odom_pose->yaw, 0.5, 1e-12);
  EXPECT_NEAR(scan.time_s, 10.05, 1e-9);
  ASSERT_EQ(log.events.size(), 4u);
  EXPECT_EQ(log.events[0].kind, SensorLog::Kind::kOdometry);
  EXPECT_EQ(log.events[1].kind, SensorLog::Kind::kLaser);
  EXPECT_EQ(log.message_counts.at("FLASER"), 2);
  EXPECT_EQ(log.message_counts.at("PARAM"), 1);
}

TEST(CarmenReaderTest, LegacyBeamSpacingFor180Beams) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"), Flaser(180, "3.0", 1.0));
  const SensorLog log = ReadOk(dir.File("a.clf"));
  EXPECT_NEAR(log.scans[0].angle_increment_rad, M_PI / 180.0, 1e-12);
  EXPECT_NEAR(log.scans[0].Bearing(179), M_PI / 2 - M_PI / 180.0, 1e-12);
}

TEST(CarmenReaderTest, OdometryTakenFromLaserWhenNoOdomLines) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"), Flaser(180, "3.0", 1.0, "0 0 0 5 6 0.3") +
                                       Flaser(180, "3.0", 1.2, "0 0 0 5.5 6 0.3"));
  const SensorLog log = ReadOk(dir.File("a.clf"));
  ASSERT_EQ(log.odometry.size(), 2u);
  EXPECT_TRUE(log.odometry_from_scans);
  EXPECT_NEAR(log.odometry[1].pose.x, 5.5, 1e-12);
  EXPECT_NEAR(log.odometry[1].time_s, 1.2, 1e-9);
}

// Odometry faster than any robot: a spike and its return cancel; a permanent jump (a reset)
// keeps the motion after it. Each jump is counted and named with file:line; laser poses
// share the odometry's frame and are re-based alike.
TEST(CarmenReaderTest, OdometryJumpsAreTakenAsNoMotion) {
  TemporaryDirectory dir;
  std::string text;
  for (int i = 0; i < 5; ++i) text += Odom(0.1 * i, 10.0 + 0.1 * i);  // lines 1-5
  text += Odom(1000.4, 10.5);                                         // line 6: a spike
  text += Odom(0.5, 10.6);                                            // line 7: back
  text += Odom(2000.6, 10.7);                                         // line 8: a reset
  text += Odom(2000.7, 10.8);
  text += Flaser(181, "2.5", 10.85, "0 0 0 2000.75 0 0");
  WriteTextFile(dir.File("jump.clf"), text);
  const SensorLog log = ReadOk(dir.File("jump.clf"));
  EXPECT_EQ(log.odometry_jumps, 3);
  ASSERT_EQ(log.jump_warnings.size(), 3u);
  EXPECT_NE(log.jump_warnings[0].find("jump.clf:6: odometry jumps"), std::string::npos)
      << log.jump_warnings[0];
  EXPECT_NE(log.jump_warnings[2].find("jump.clf:8:"), std::string::npos) << log.jump_warnings[2];
  ASSERT_EQ(log.odometry.size(), 9u);
  EXPECT_NEAR(log.odometry[5].pose.x, 0.4, 1e-9);  // the spike: no motion
  EXPECT_NEAR(log.odometry[6].pose.x, 0.4, 1e-9);  // its return: no motion either
  EXPECT_NEAR(log.odometry[7].pose.x, 0.4, 1e-9);  // the reset
  EXPECT_NEAR(log.odometry[8].pose.x, 0.5, 1e-9);  // the motion after it kept
  ASSERT_TRUE(log.scans[0].odom_pose.has_value());
  EXPECT_NEAR(log.scans[0].odom_pose->x, 0.55, 1e-9);
  // Off: the poses as logged.
  CarmenReaderOptions off;
  off.max_odometry_speed_mps = 0.0;
  const SensorLog raw = ReadOk(dir.File("jump.clf"), off);
  EXPECT_EQ(raw.odometry_jumps, 0);
  EXPECT_NEAR(raw.odometry[8].pose.x, 2000.7, 1e-9);
}

// The stream sees each message once, in file order, completed as ReadCarmenLog completes
// it: a legacy laser's max range and mounting come from the whole log (here a PARAM line
// after the scans, and the largest reading), and the reordered messages are counted alike.
TEST(CarmenReaderTest, TheStreamGivesWhatTheWholeReadGives) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("s.clf"), Odom(0.0, 10.0) + Flaser(181, "2.5", 10.05) + Odom(0.1, 10.2) +
                                       Flaser(181, "7.5", 10.15) + Odom(0.2, 10.1) +
                                       "IMU 0.1 0.2 0.3 10.3 host 10.3\n" +
                                       "PARAM robot_frontlaser_offset 0.2 host 0\n");
  const SensorLog whole = ReadOk(dir.File("s.clf"));
  std::vector<LaserScan> scans;
  std::vector<OdometryReading> odometry;
  int imu = 0;
  CarmenVisitor visit;
  visit.scan = [&](const LaserScan& scan) { scans.push_back(scan); };
  visit.odometry = [&](const OdometryReading& reading) { odometry.push_back(reading); };
  visit.imu = [&](const ImuReading&) { ++imu; };
  SensorLog summary;
  ASSERT_TRUE(ScanCarmenLog(dir.File("s.clf"), {}, visit, &summary).ok());
  ASSERT_EQ(scans.size(), 2u);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    EXPECT_EQ(scans[i].time_s, whole.scans[i].time_s);
    EXPECT_EQ(scans[i].range_max_m, whole.scans[i].range_max_m);
    EXPECT_NEAR(scans[i].range_max_m, 7.5, 1e-6);
    EXPECT_EQ(scans[i].T_robot_laser.x, 0.2);
    EXPECT_EQ(scans[i].ranges_m, whole.scans[i].ranges_m);
  }
  ASSERT_EQ(odometry.size(), 3u);
  EXPECT_EQ(odometry[2].time_s, 10.1);  // file order: the stream does not sort
  EXPECT_EQ(imu, 1);
  EXPECT_EQ(summary.reordered_messages, whole.reordered_messages);
  EXPECT_EQ(summary.reordered_messages, 1);
  EXPECT_TRUE(summary.scans.empty() && summary.odometry.empty() && summary.imu.empty());
  EXPECT_EQ(summary.message_counts.at("FLASER"), 2);
  // A bad file is an error in the stream too.
  WriteTextFile(dir.File("empty.clf"), "");
  EXPECT_FALSE(ScanCarmenLog(dir.File("empty.clf"), {}, visit, &summary).ok());
}

// The stream's replay is the whole read's event stream, also where the whole read reorders
// across kinds (a scan stamped before the odometry above it), repeats stamps (odometry
// before the scan at one instant) and makes odometry of the scans' poses (no ODOM lines).
TEST(CarmenReaderTest, TheStreamReplaysTheWholeReadInTimeOrder) {
  TemporaryDirectory dir;
  const std::string with_odometry = Odom(0.0, 10.0) + Flaser(181, "2.5", 10.05) + Odom(0.1, 10.2) +
                                    Flaser(181, "7.5", 10.15) + Odom(0.2, 10.1) +
                                    "IMU 0.1 0.2 0.3 10.3 host 10.3\n" + Flaser(181, "3.5", 10.3) +
                                    Odom(0.3, 10.3) + Flaser(181, "4.5", 9.0) + Odom(0.4, 10.4) +
                                    "PARAM robot_frontlaser_offset 0.2 host 0\n";
  const std::string scans_only =
      Flaser(181, "2.5", 10.05) + Flaser(181, "7.5", 10.15) + Flaser(181, "3.5", 10.1);
  for (const std::string& text : {with_odometry, scans_only}) {
    WriteTextFile(dir.File("s.clf"), text);
    const SensorLog whole = ReadOk(dir.File("s.clf"));
    std::unique_ptr<CarmenLogStream> stream;
    ASSERT_TRUE(CarmenLogStream::Open(dir.File("s.clf"), {}, &stream).ok());
    EXPECT_EQ(testing::ReplayedMessages(*stream),
              testing::ReplayedMessages(LoadedLogSource(whole)));
    EXPECT_EQ(stream->counts().odometry, static_cast<int>(whole.odometry.size()));
    EXPECT_EQ(stream->summary().odometry_from_scans, whole.odometry_from_scans);
    EXPECT_EQ(stream->summary().reordered_messages, whole.reordered_messages);
    EXPECT_EQ(stream->duration_s(), whole.Duration());
  }
  // The scan stamped 9.0 after one of 10.3: the window is 1.3 s.
  WriteTextFile(dir.File("s.clf"), with_odometry);
  std::unique_ptr<CarmenLogStream> late;
  ASSERT_TRUE(CarmenLogStream::Open(dir.File("s.clf"), {}, &late).ok());
  EXPECT_NEAR(late->reorder_window_s(), 1.3, 1e-9);
  // Errors as the whole read's.
  std::unique_ptr<CarmenLogStream> stream;
  WriteTextFile(dir.File("empty.clf"), "");
  EXPECT_EQ(CarmenLogStream::Open(dir.File("empty.clf"), {}, &stream).code(),
            Status::Code::kInvalidInput);
}

TEST(CarmenReaderTest, RobotLaserCarriesAnglesRangeAndOffset) {
  TemporaryDirectory dir;
  // 5 beams from -60 deg in 30 deg steps, max 5.6 m; laser 0.2 m ahead of the robot at yaw 90.
  const std::string line =
      "ROBOTLASER1 0 -1.0471975512 2.0943951024 0.5235987756 5.6 0.01 0 5 1 2 3 4 5.6 0 "
      "0.0 1.2 1.5707963268 0.0 1.0 1.5707963268 0 0 0 0 0 7.5 host 7.5\n";
  WriteTextFile(dir.File("a.clf"), line);
  const SensorLog log = ReadOk(dir.File("a.clf"));
  ASSERT_EQ(log.scans.size(), 1u);
  const LaserScan& scan = log.scans[0];
  EXPECT_EQ(scan.size(), 5);
  EXPECT_NEAR(scan.angle_min_rad, -M_PI / 3, 1e-9);
  EXPECT_NEAR(scan.angle_increment_rad, M_PI / 6, 1e-9);
  EXPECT_NEAR(scan.range_max_m, 5.6, 1e-12);
  EXPECT_FALSE(scan.IsHit(4));  // at max range
  EXPECT_TRUE(scan.IsHit(0));
  EXPECT_TRUE(testing::PoseNear(scan.T_robot_laser, Pose2(0.2, 0.0, 0.0), 1e-9, 1e-9));
  EXPECT_TRUE(log.odometry_from_scans);
}

TEST(CarmenReaderTest, RawLaserAndBothImuForms) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"),
                "RAWLASER2 0 -1.5707963 3.1415926 1.5707963 30 0.01 0 3 1 2 3 0 4.0 host 4.0\n"
                "IMU 0.25 0.1 -0.2 4.01 host 4.01\n"
                "IMU 0.1 0.2 9.8 1 0 0 0 0.3 0.2 0.1 0.01 0.02 0.5 4.02 host 4.02\n");
  const SensorLog log = ReadOk(dir.File("a.clf"));
  ASSERT_EQ(log.scans.size(), 1u);
  EXPECT_EQ(log.scans[0].sensor_id, 1);
  ASSERT_EQ(log.imu.size(), 2u);
  EXPECT_DOUBLE_EQ(log.imu[0].gyro_z_radps, 0.25);
  EXPECT_DOUBLE_EQ(log.imu[0].accel_y_mps2, -0.2);
  EXPECT_DOUBLE_EQ(log.imu[1].gyro_z_radps, 0.5);
  EXPECT_DOUBLE_EQ(log.imu[1].accel_x_mps2, 0.1);
}

TEST(CarmenReaderTest, InvalidRangesBecomeInvalidBeams) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"),
                "FLASER 5 1.0 nan -2.0 0 inf 0 0 0 0 0 0 1.0 host 1.0\n" + Flaser(5, "3.0", 2.0));
  const SensorLog log = ReadOk(dir.File("a.clf"));
  ASSERT_EQ(log.scans.size(), 2u);
  const LaserScan& scan = log.scans[0];
  EXPECT_TRUE(scan.IsHit(0));
  for (int i = 1; i < 5; ++i) {
    EXPECT_FALSE(scan.IsHit(i)) << i;
    EXPECT_TRUE(std::isnan(scan.ranges_m[i])) << i;
  }
}

TEST(CarmenReaderTest, BadLinesAreCountedWarningsWithFileAndLine) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("bad.clf"),
                Flaser(10, "1.0", 1.0) +                     // line 1: fine
                    "FLASER 10 1 2 3\n" +                    // line 2: truncated
                    "ODOM 1 2 abc 0 0 0 3 h 3\n" +           // line 3: non-numeric
                    "FLASER 12 1 1 1 0 0 0 0 0 0 1 h 1\n" +  // line 4: beam count disagrees
                    "WEIRDMSG 1 2 3\n" +                     // line 5: unknown type
                    "SYNC tag\n" +                           // line 6: known, ignored
                    "FLASER -3 0 0 0 0 0 0 1 h 1\n" +        // line 7: bad count
                    Odom(0.0, 2.0));                         // line 8: fine
  SensorLog log = ReadOk(dir.File("bad.clf"));
  EXPECT_EQ(log.scans.size(), 1u);
  EXPECT_EQ(log.odometry.size(), 1u);
  EXPECT_EQ(log.skipped_lines, 5);
  ASSERT_EQ(log.warnings.size(), 5u);
  EXPECT_NE(log.warnings[0].find("bad.clf:2:"), std::string::npos) << log.warnings[0];
  EXPECT_NE(log.warnings[1].find("bad.clf:3:"), std::string::npos) << log.warnings[1];
  EXPECT_NE(log.warnings[1].find("abc"), std::string::npos) << log.warnings[1];
  EXPECT_NE(log.warnings[2].find("bad.clf:4:"), std::string::npos) << log.warnings[2];
  EXPECT_NE(log.warnings[3].find("unknown message type 'WEIRDMSG'"), std::string::npos);
  EXPECT_NE(log.warnings[4].find("bad beam count"), std::string::npos);

  CarmenReaderOptions strict;
  strict.strict = true;
  const Status status = ReadCarmenLog(dir.File("bad.clf"), strict, &log);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_NE(status.message().find("bad.clf:2:"), std::string::npos) << status.message();
}

TEST(CarmenReaderTest, HugeBeamCountIsRejectedNotAllocated) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"), "FLASER 1000000000 1 2 3\n" + Flaser(3, "1.0", 1.0));
  const SensorLog log = ReadOk(dir.File("a.clf"));
  EXPECT_EQ(log.skipped_lines, 1);
}

// Found by fuzz/carmen_reader_fuzzer: a reading beyond float's range was stored as inf,
// one that rounds to zero as 0, instead of an invalid (NaN) beam.
TEST(CarmenReaderTest, RangesOutsideFloatBecomeInvalidBeams) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"),
                "FLASER 4 1e39 1e-50 " + std::string(60, '9') + " 2.5 0 0 0 0 0 0 1.0 host 1.0\n");
  const SensorLog log = ReadOk(dir.File("a.clf"));
  ASSERT_EQ(log.scans.size(), 1u);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isnan(log.scans[0].ranges_m[i])) << i;
  EXPECT_FLOAT_EQ(log.scans[0].ranges_m[3], 2.5f);
}

// Finite numbers whose geometry is not finite (checks of fuzz/carmen_reader_fuzzer): the
// lines are skipped instead of giving NaN bearings or an infinite laser mounting.
TEST(CarmenReaderTest, LinesWithNonFiniteGeometryAreSkipped) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"),
                "FLASER 1 2.0 0 0 0 0 0 0 1 host 1\n"  // one beam: increment pi / 0
                "ROBOTLASER1 0 -1.5 3.1 1e308 5.6 0.01 0 3 1 2 3 0 0 0 0 0 0 0 0 0 0 0 0 "
                "2 host 2\n"  // last bearing -1.5 + 2 x 1e308
                "ROBOTLASER1 0 -1.5 3.1 0.1 5.6 0.01 0 3 1 2 3 0 1e308 0 0 -1e308 0 0 0 0 0 0 "
                "0 3 host 3\n" +  // mounting 2e308 m
                    Flaser(3, "1.0", 4.0));
  const SensorLog log = ReadOk(dir.File("a.clf"));
  EXPECT_EQ(log.scans.size(), 1u);
  EXPECT_EQ(log.skipped_lines, 3);
  ASSERT_EQ(log.warnings.size(), 3u);
  EXPECT_NE(log.warnings[0].find("a.clf:1: a FLASER/RLASER sweep needs at least 2 beams"),
            std::string::npos)
      << log.warnings[0];
  EXPECT_NE(log.warnings[1].find("a.clf:2: start angle + (beams - 1) x resolution"),
            std::string::npos)
      << log.warnings[1];
  EXPECT_NE(log.warnings[2].find("a.clf:3: the laser and robot poses are too far apart"),
            std::string::npos)
      << log.warnings[2];
}

// A token with a carriage return or a NUL inside is quoted escaped: warnings stay one line
// (the same fault fuzz/g2o_io_fuzzer and fuzz/map_io_fuzzer found in those readers).
TEST(CarmenReaderTest, WarningsStayOneLine) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"), std::string("ODOM 1\r2 0 0 0 0 0 1 host 1\nODOM 3") + '\0' +
                                       " 0 0 0 0 0 1 host 1\n" + Odom(0.0, 2.0));
  const SensorLog log = ReadOk(dir.File("a.clf"));
  ASSERT_EQ(log.warnings.size(), 2u);
  EXPECT_NE(log.warnings[0].find("'1\\x0d2'"), std::string::npos) << log.warnings[0];
  EXPECT_NE(log.warnings[1].find("'3\\x00'"), std::string::npos) << log.warnings[1];
  for (const std::string& warning : log.warnings) {
    EXPECT_EQ(warning.find_first_of(std::string("\r\n\0", 3)), std::string::npos) << warning;
  }
}

TEST(CarmenReaderTest, FileLevelErrors) {
  TemporaryDirectory dir;
  SensorLog log;
  Status status = ReadCarmenLog(dir.File("missing.clf"), {}, &log);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("no such file"), std::string::npos);

  status = ReadCarmenLog(dir.path(), {}, &log);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("is a directory"), std::string::npos);

  WriteTextFile(dir.File("empty.clf"), "");
  status = ReadCarmenLog(dir.File("empty.clf"), {}, &log);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("empty file"), std::string::npos);

  WriteTextFile(dir.File("junk.clf"), "hello world\nthis is not a log\n");
  status = ReadCarmenLog(dir.File("junk.clf"), {}, &log);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("no CARMEN messages"), std::string::npos);
}

std::string SampleLog() {
  std::string text;
  for (int i = 0; i < 200; ++i)
    text += Odom(0.01 * i, i * 0.1) + Flaser(181, "4.25", i * 0.1 + 0.05);
  return text;
}

TEST(CarmenReaderTest, ReadsGzipAndBzip2ByContent) {
  TemporaryDirectory dir;
  const std::string text = SampleLog();
  gzFile gz = gzopen(dir.File("log.gz").c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, text.data(), text.size()), static_cast<int>(text.size()));
  gzclose(gz);

  std::string compressed(text.size() + 1024, '\0');
  unsigned int compressed_size = compressed.size();
  ASSERT_EQ(BZ2_bzBuffToBuffCompress(compressed.data(), &compressed_size,
                                     const_cast<char*>(text.data()), text.size(), 9, 0, 0),
            BZ_OK);
  compressed.resize(compressed_size);
  // Two concatenated streams, as pbzip2 writes: both must be read.
  testing::WriteTextFile(dir.File("log.bz2"), compressed + compressed);

  const SensorLog from_gz = ReadOk(dir.File("log.gz"));
  const SensorLog from_bz2 = ReadOk(dir.File("log.bz2"));
  EXPECT_EQ(from_gz.scans.size(), 200u);
  EXPECT_EQ(from_bz2.scans.size(), 400u);
  EXPECT_FLOAT_EQ(from_bz2.scans[399].ranges_m[180], 4.25f);

  // A corrupt bzip2 file (payload bytes flipped) is an error with the file name.
  std::string corrupt = compressed;
  for (size_t i = 40; i < corrupt.size() && i < 400; i += 7) corrupt[i] ^= 0x5a;
  testing::WriteTextFile(dir.File("corrupt.bz2"), corrupt);
  SensorLog log;
  Status status = ReadCarmenLog(dir.File("corrupt.bz2"), {}, &log);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("corrupt.bz2"), std::string::npos) << status.message();
  EXPECT_NE(status.message().find("bzip2"), std::string::npos) << status.message();

  // A truncated one too.
  testing::WriteTextFile(dir.File("short.bz2"), compressed.substr(0, compressed.size() / 2));
  status = ReadCarmenLog(dir.File("short.bz2"), {}, &log);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("bzip2"), std::string::npos) << status.message();
}

// A hand-made input run through fuzz/carmen_reader_fuzzer, 3 KB of bzip2 holding one 3 GB
// line of 'A's, timed out while the line reader doubled its buffer towards gigabytes.
// Lines are now bounded (32 MiB); here 40 KB of gzip hold one 40 MB line.
TEST(CarmenReaderTest, OverlongLineIsAnErrorNotAnAllocation) {
  TemporaryDirectory dir;
  const std::string line(40 << 20, 'A');
  gzFile gz = gzopen(dir.File("bomb.gz").c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  const std::string head = Odom(0.0, 1.0);
  ASSERT_EQ(gzwrite(gz, head.data(), head.size()), static_cast<int>(head.size()));
  ASSERT_EQ(gzwrite(gz, line.data(), line.size()), static_cast<int>(line.size()));
  gzclose(gz);
  SensorLog log;
  const Status status = ReadCarmenLog(dir.File("bomb.gz"), {}, &log);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("bomb.gz:2: line longer than 32 MiB"), std::string::npos)
      << status.message();
}

}  // namespace
}  // namespace hslam
