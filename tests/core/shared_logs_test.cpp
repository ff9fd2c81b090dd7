// Reads the three shared benchmark logs and pins their message counts (radish README).
#include <gtest/gtest.h>

#include "core/carmen_reader.h"
#include "tests/testing/log_messages.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

struct Expected {
  const char* file;
  size_t scans;
  size_t odometry;
  int beams;
};

class SharedLogsTest : public ::testing::TestWithParam<Expected> {};

TEST_P(SharedLogsTest, ReadsExactCounts) {
  const Expected& expected = GetParam();
  HSLAM_REQUIRE_DATA(std::string("radish/") + expected.file, path);
  SensorLog log;
  const Status status = ReadCarmenLog(path, {}, &log);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(log.scans.size(), expected.scans);
  EXPECT_EQ(log.odometry.size(), expected.odometry);
  EXPECT_FALSE(log.odometry_from_scans);
  EXPECT_EQ(log.skipped_lines, 0);
  EXPECT_EQ(log.scans.front().size(), expected.beams);
  for (size_t i = 1; i < log.events.size(); ++i)
    ASSERT_LE(log.events[i - 1].time_s, log.events[i].time_s);
}

// hslam map streams the log: the stream must replay exactly the messages, in exactly the
// order, of the log read whole (intel's stamps go backwards), and hold only a window of
// them.
TEST_P(SharedLogsTest, TheStreamReplaysTheWholeLog) {
  const Expected& expected = GetParam();
  HSLAM_REQUIRE_DATA(std::string("radish/") + expected.file, path);
  SensorLog log;
  ASSERT_TRUE(ReadCarmenLog(path, {}, &log).ok());
  std::unique_ptr<CarmenLogStream> stream;
  ASSERT_TRUE(CarmenLogStream::Open(path, {}, &stream).ok());
  const LoadedLogSource loaded(log);
  EXPECT_EQ(stream->counts().front_scans, loaded.counts().front_scans);
  EXPECT_EQ(stream->counts().odometry, loaded.counts().odometry);
  EXPECT_EQ(stream->counts().imu, loaded.counts().imu);
  EXPECT_EQ(stream->duration_s(), log.Duration());
  EXPECT_EQ(stream->summary().reordered_messages, log.reordered_messages);
  // What the stream holds: the messages of under a second.
  EXPECT_LT(stream->reorder_window_s(), 1.0);
  const std::vector<std::string> streamed = testing::ReplayedMessages(*stream);
  const std::vector<std::string> whole = testing::ReplayedMessages(loaded);
  ASSERT_EQ(streamed.size(), whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i) ASSERT_EQ(streamed[i], whole[i]) << i;
  // A visitor that says stop ends the replay there.
  EXPECT_EQ(testing::ReplayedMessages(*stream, 100).size(), 100u);
}

INSTANTIATE_TEST_SUITE_P(Radish, SharedLogsTest,
                         ::testing::Values(Expected{"intel.clf.bz2", 13631, 26915, 180},
                                           Expected{"aces.clf.bz2", 7374, 7375, 180},
                                           Expected{"fr079.clf.bz2", 4934, 8951, 360}));

TEST(SharedLogsTest, Fr079LaserSitsBehindTheOdometryOrigin) {
  HSLAM_REQUIRE_DATA("radish/fr079.clf.bz2", path);
  SensorLog log;
  ASSERT_TRUE(ReadCarmenLog(path, {}, &log).ok());
  EXPECT_NEAR(log.scans[0].T_robot_laser.x, -0.04, 1e-9);
  EXPECT_NEAR(log.scans[0].range_max_m, 80.99, 1e-9);
}

}  // namespace
}  // namespace hslam
