#include "bag/bag_log_stream.h"

#include <gtest/gtest.h>

#include <vector>

#include "bag/bag_reader.h"

namespace hslam::bag {
namespace {

std::string Fixture(const std::string& name) {
  return std::string(HSLAM_BAG_FIXTURE_DIR) + "/" + name;
}

struct Event {
  SensorLog::Kind kind;
  double time_s;
  bool operator==(const Event& o) const { return kind == o.kind && time_s == o.time_s; }
};

std::vector<Event> Replay(const LogSource& source, int stop_after = -1) {
  std::vector<Event> events;
  const auto add = [&](SensorLog::Kind kind, double time_s) {
    events.push_back({kind, time_s});
    return stop_after < 0 || int(events.size()) < stop_after;
  };
  LogVisitor visit;
  visit.scan = [&](const LaserScan& scan) { return add(SensorLog::Kind::kLaser, scan.time_s); };
  visit.odometry = [&](const OdometryReading& r) {
    return add(SensorLog::Kind::kOdometry, r.time_s);
  };
  visit.imu = [&](const ImuReading& r) { return add(SensorLog::Kind::kImu, r.time_s); };
  EXPECT_TRUE(source.Replay(visit).ok());
  return events;
}

// The stream replays, as often as asked, the messages ReadBagLog loads, in its event order.
TEST(BagLogStreamTest, ReplaysReadBagLogsEventStream) {
  for (const char* name : {"basic_lz4.mcap", "tf_odometry.mcap"}) {
    SCOPED_TRACE(name);
    std::unique_ptr<BagLogStream> stream;
    const Status status = BagLogStream::Open(Fixture(name), {}, &stream);
    ASSERT_TRUE(status.ok()) << status.message();
    SensorLog log;
    ASSERT_TRUE(ReadBagLog(Fixture(name), {}, &log).ok());
    EXPECT_EQ(stream->counts().front_scans, int(log.scans.size()));
    EXPECT_EQ(stream->counts().odometry, int(log.odometry.size()));
    EXPECT_EQ(stream->counts().imu, int(log.imu.size()));
    EXPECT_NEAR(stream->duration_s(), log.Duration(), 1e-9);
    EXPECT_EQ(stream->summary().message_counts, log.message_counts);
    std::vector<Event> expected;
    for (const SensorLog::Event& e : log.events) expected.push_back({e.kind, e.time_s});
    EXPECT_EQ(Replay(*stream), expected);
    EXPECT_EQ(Replay(*stream), expected);      // again
    EXPECT_EQ(Replay(*stream, 3).size(), 3u);  // a visitor stops it
  }
}

TEST(BagLogStreamTest, OpenFailsAsReadBagLogDoes) {
  std::unique_ptr<BagLogStream> stream;
  const Status status = BagLogStream::Open(Fixture("two_scan_topics.mcap"), {}, &stream);
  EXPECT_NE(status.message().find("choose one with --scan-topic"), std::string::npos);
  EXPECT_FALSE(BagLogStream::Open(Fixture("cdr_overrun.mcap"), {}, &stream).ok());
}

}  // namespace
}  // namespace hslam::bag
