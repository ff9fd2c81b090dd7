// Logs a mapping run must survive: time stamps going backwards or repeating, odometry
// jumping kilometres, scans of all-NaN, a line of a million beams. Each gives a clear
// error or a documented, counted recovery; none crashes, hangs or grows memory unbounded.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/builtin_worlds.h"
#include "core/carmen_writer.h"
#include "core/simulator.h"
#include "core/trajectory_io.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::JsonNumber;
using testing::RunHslam;
using testing::TemporaryDirectory;

// The first 40 s of the simulated office (400 scans).
SensorLog ShortOffice() {
  BuiltinWorld world;
  EXPECT_TRUE(MakeBuiltinWorld("office", &world).ok());
  SimulationResult sim;
  EXPECT_TRUE(Simulate(world, {}, &sim).ok());
  SensorLog log = std::move(sim.log);
  log.scans.resize(400);
  while (!log.odometry.empty() && log.odometry.back().time_s > log.scans.back().time_s)
    log.odometry.pop_back();
  log.imu.clear();
  log.BuildEventStream();
  return log;
}

// Runs `hslam map` with the frontend; returns the exit code and fills the run's report.
int MapWithFrontend(const TemporaryDirectory& dir, SensorLog log, std::string* report,
                    std::string* err) {
  log.BuildEventStream();  // the writer replays the event stream
  EXPECT_TRUE(WriteCarmenLog(dir.File("log.clf"), log).ok());
  const int code = RunHslam(
      "map " + dir.File("log.clf") + " --method frontend --particles 20 --out " + dir.File("run"),
      nullptr, err);
  *report = testing::ReadTextFile(dir.File("run/report.json"));
  return code;
}

TEST(HostileInputTest, TimeStampsGoingBackwardsAreSortedAndCounted) {
  // The log as text, with ten laser lines moved 10 s later in the file than their stamps.
  std::vector<std::string> lines;
  {
    const std::string text = FormatCarmenLog(ShortOffice());
    size_t start = 0;
    for (size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
      lines.push_back(text.substr(start, end - start + 1));
  }
  std::vector<size_t> laser_lines;
  for (size_t i = 0; i < lines.size(); ++i)
    if (lines[i].rfind("FLASER", 0) == 0) laser_lines.push_back(i);
  ASSERT_EQ(laser_lines.size(), 400u);
  std::vector<std::string> moved;
  for (int k = 100; k < 110; ++k) moved.push_back(std::move(lines[laser_lines[k]]));
  std::string text;
  for (size_t i = 0; i < lines.size(); ++i) {
    text += lines[i];
    if (i == laser_lines[200])
      for (const std::string& line : moved) text += line;
  }
  TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("log.clf"), text);
  std::string err;
  ASSERT_EQ(RunHslam("map " + dir.File("log.clf") + " --method frontend --particles 20 --out " +
                         dir.File("run"),
                     nullptr, &err),
            0)
      << err;
  const std::string report = testing::ReadTextFile(dir.File("run/report.json"));
  EXPECT_NE(err.find("time stamps going backwards were put in time order"), std::string::npos)
      << err;
  EXPECT_GE(JsonNumber(report, {"reordered_messages"}), 1.0) << report;
  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(dir.File("run/trajectory.tum"), &trajectory).ok());
  ASSERT_EQ(trajectory.size(), 400u);
  for (size_t k = 1; k < trajectory.size(); ++k)
    EXPECT_LE(trajectory[k - 1].time_s, trajectory[k].time_s) << k;
}

TEST(HostileInputTest, RepeatedTimeStampsKeepOnePosePerScan) {
  SensorLog log = ShortOffice();
  for (int k = 200; k < 220; ++k) log.scans[k].time_s = log.scans[199].time_s;
  TemporaryDirectory dir;
  std::string report, err;
  ASSERT_EQ(MapWithFrontend(dir, log, &report, &err), 0) << err;
  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(dir.File("run/trajectory.tum"), &trajectory).ok());
  EXPECT_EQ(trajectory.size(), 400u);
  for (const StampedPose& p : trajectory) ASSERT_TRUE(std::isfinite(p.pose.x));
}

TEST(HostileInputTest, OdometryJumpOfKilometresKeepsMemoryBounded) {
  SensorLog log = ShortOffice();
  const Pose2 jump(5000.0, -3000.0, 0.0);
  for (OdometryReading& o : log.odometry)
    if (o.time_s > log.scans[200].time_s) o.pose = jump * o.pose;
  for (size_t k = 201; k < log.scans.size(); ++k)
    if (log.scans[k].odom_pose) log.scans[k].odom_pose = jump * *log.scans[k].odom_pose;
  TemporaryDirectory dir;
  std::string report, err;
  ASSERT_EQ(MapWithFrontend(dir, log, &report, &err), 0) << err;
  EXPECT_LT(JsonNumber(report, {"peak_memory_mib"}), 300.0) << report;
  // The laser overrules the jump: the map stays the size of the office, not 6 km wide.
  EXPECT_LT(JsonNumber(report, {"width_px"}), 2000.0) << report;
}

TEST(HostileInputTest, AllNanScansGiveAnOdometryTrackNotACrash) {
  SensorLog log = ShortOffice();
  for (LaserScan& scan : log.scans)
    for (float& r : scan.ranges_m) r = std::numeric_limits<float>::quiet_NaN();
  TemporaryDirectory dir;
  std::string report, err;
  ASSERT_EQ(MapWithFrontend(dir, log, &report, &err), 0) << err;
  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(dir.File("run/trajectory.tum"), &trajectory).ok());
  EXPECT_EQ(trajectory.size(), 400u);
  for (const StampedPose& p : trajectory)
    ASSERT_TRUE(std::isfinite(p.pose.x) && std::isfinite(p.pose.yaw));
}

TEST(HostileInputTest, MillionBeamLineIsSkippedWithItsLineNumber) {
  TemporaryDirectory dir;
  std::string text = "FLASER 1000000";
  text.reserve(4200000);
  for (int i = 0; i < 1000000; ++i) text += " 1.5";
  text += " 0 0 0 0 0 0 1.0 host 1.0\n";
  text += "FLASER 3 1 2 3 0 0 0 0 0 0 2.0 host 2.0\n";
  testing::WriteTextFile(dir.File("log.clf"), text);
  std::string out, err;
  EXPECT_EQ(RunHslam("info " + dir.File("log.clf"), &out, &err), 0) << err;
  EXPECT_NE(err.find("log.clf:1:"), std::string::npos) << err;
}

}  // namespace
}  // namespace hslam
