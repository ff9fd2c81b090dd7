// The CARMEN -> MCAP round trip (tests/fixtures/bag/carmen_to_mcap.js on a simulated office
// slice) and bad bags through the command line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "apps/commands.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;

std::string Fixture(const std::string& name) {
  return std::string(HSLAM_BAG_FIXTURE_DIR) + "/" + name;
}

// A CARMEN log and its MCAP copy, opened as a command opens its log, replay the same scans
// at the same times, and the MCAP's odometry at each scan is the pose the FLASER line
// carries.
TEST(BagRoundTripTest, TheMcapCopyOfACarmenLogReplaysItsScans) {
  std::unique_ptr<RecordedLog> carmen, mcap;
  ASSERT_TRUE(apps::OpenLogForMapping(Fixture("office_slice.clf.bz2"), {}, {}, true, &carmen).ok());
  const Status status = apps::OpenLogForMapping(Fixture("office_slice.mcap"), {}, {}, true, &mcap);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(carmen->counts().front_scans, 150);
  EXPECT_EQ(mcap->counts().front_scans, 150);
  EXPECT_EQ(mcap->counts().odometry, 150);
  std::vector<LaserScan> a, b;
  std::vector<OdometryReading> odometry;
  LogVisitor visit_a, visit_b;
  visit_a.scan = [&](const LaserScan& scan) {
    a.push_back(scan);
    return true;
  };
  visit_b.scan = [&](const LaserScan& scan) {
    b.push_back(scan);
    return true;
  };
  visit_b.odometry = [&](const OdometryReading& reading) {
    odometry.push_back(reading);
    return true;
  };
  ASSERT_TRUE(carmen->Replay(visit_a).ok());
  ASSERT_TRUE(mcap->Replay(visit_b).ok());
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(odometry.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].time_s, b[i].time_s) << i;
    EXPECT_EQ(a[i].angle_min_rad, b[i].angle_min_rad);
    EXPECT_EQ(a[i].angle_increment_rad, b[i].angle_increment_rad);
    EXPECT_EQ(a[i].range_max_m, b[i].range_max_m);
    EXPECT_EQ(a[i].T_robot_laser.x, b[i].T_robot_laser.x);
    ASSERT_EQ(a[i].ranges_m.size(), b[i].ranges_m.size());
    for (std::size_t k = 0; k < a[i].ranges_m.size(); ++k) {
      if (!std::isnan(a[i].ranges_m[k])) {
        EXPECT_EQ(a[i].ranges_m[k], b[i].ranges_m[k]);
      }
    }
    ASSERT_TRUE(a[i].odom_pose.has_value());
    EXPECT_EQ(odometry[i].time_s, a[i].time_s);
    EXPECT_EQ(odometry[i].pose.x, a[i].odom_pose->x);
    EXPECT_EQ(odometry[i].pose.y, a[i].odom_pose->y);
    EXPECT_NEAR(odometry[i].pose.yaw, a[i].odom_pose->yaw, 1e-15);  // via a quaternion
  }
}

// A CARMEN log and its MCAP copy map to the same trajectory, byte for byte.
TEST(BagRoundTripTest, TheMcapCopyOfACarmenLogMapsIdentically) {
  TemporaryDirectory dir;
  for (const char* method : {"odometry", "psm", "frontend", "hybrid"}) {
    SCOPED_TRACE(method);
    std::string err;
    const std::string options = std::string(" --method ") + method + " --quiet --out ";
    ASSERT_EQ(RunHslam("map " + Fixture("office_slice.clf.bz2") + options + dir.File("clf"),
                       nullptr, &err),
              0)
        << err;
    ASSERT_EQ(
        RunHslam("map " + Fixture("office_slice.mcap") + options + dir.File("mcap"), nullptr, &err),
        0)
        << err;
    const std::string carmen = ReadTextFile(dir.File("clf/trajectory.tum"));
    EXPECT_EQ(std::count(carmen.begin(), carmen.end(), '\n'), 151);  // header + 150 scans
    EXPECT_EQ(carmen, ReadTextFile(dir.File("mcap/trajectory.tum")));
  }
}

// localize and refine --log read the bag through the same call (OpenLogForMapping).
TEST(BagRoundTripTest, LocalizeAndRefineGiveTheSameTrajectoryOnTheMcapCopy) {
  TemporaryDirectory dir;
  std::string err;
  ASSERT_EQ(RunHslam("map " + Fixture("office_slice.clf.bz2") + " --quiet --out " + dir.File("run"),
                     nullptr, &err),
            0)
      << err;
  for (const char* log : {"office_slice.clf.bz2", "office_slice.mcap"}) {
    const std::string name = log == std::string("office_slice.mcap") ? "mcap" : "clf";
    ASSERT_EQ(RunHslam("localize " + Fixture(log) + " --map " + dir.File("run/map.yaml") +
                           " --initial 0,0,0 --quiet --out " + dir.File("localize-" + name),
                       nullptr, &err),
              0)
        << err;
    ASSERT_EQ(RunHslam("refine " + dir.File("run") + " --log " + Fixture(log) + " --quiet --out " +
                           dir.File("refine-" + name),
                       nullptr, &err),
              0)
        << err;
  }
  EXPECT_EQ(ReadTextFile(dir.File("localize-clf/trajectory.tum")),
            ReadTextFile(dir.File("localize-mcap/trajectory.tum")));
  EXPECT_EQ(ReadTextFile(dir.File("refine-clf/trajectory.tum")),
            ReadTextFile(dir.File("refine-mcap/trajectory.tum")));
}

// compare passes a bag's topic options on to its runs: without --scan-topic the bag with
// two scan topics fails the run; with it the run maps the rear laser, as map alone does.
TEST(BagRoundTripTest, ComparePassesTheTopicOptionsToItsRuns) {
  TemporaryDirectory dir;
  const std::string bag = Fixture("two_scan_topics.mcap");
  std::string out, err;
  ASSERT_EQ(RunHslam("map " + bag + " --scan-topic /scan_rear --method psm --motion laser --quiet" +
                         " --out " + dir.File("map"),
                     &out, &err),
            0)
      << err;
  const std::string compare = "compare " + bag + " --methods psm:laser --groundtruth " +
                              dir.File("map/trajectory.tum") + " --quiet --out ";
  EXPECT_EQ(RunHslam(compare + dir.File("without"), &out, &err), 1);
  EXPECT_NE(err.find("choose one with --scan-topic"), std::string::npos) << err;
  ASSERT_EQ(RunHslam(compare + dir.File("with") + " --scan-topic /scan_rear", &out, &err), 0)
      << err;
  EXPECT_EQ(ReadTextFile(dir.File("with/runs/psm-laser/trajectory.tum")),
            ReadTextFile(dir.File("map/trajectory.tum")));
}

TEST(BagRoundTripTest, InfoListsTheTopicsThenTheLaserAsForCarmen) {
  std::string out, err;
  ASSERT_EQ(RunHslam("info " + Fixture("basic_zstd.mcap"), &out, &err), 0) << err;
  EXPECT_NE(out.find("format:        MCAP (profile ros2)"), std::string::npos) << out;
  EXPECT_NE(out.find("/scan       sensor_msgs/msg/LaserScan       10 msgs     10.00 Hz  laser"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("laser 0:       10 scans, 10.00 Hz"), std::string::npos) << out;
  EXPECT_NE(out.find("  mounting:     x 0.150 m, y 0.020 m, yaw 5.7 deg"), std::string::npos);
  EXPECT_NE(out.find("odometry:      10 readings"), std::string::npos);
  EXPECT_NE(out.find("imu:           20 readings"), std::string::npos);
  ASSERT_EQ(
      RunHslam("info " + Fixture("two_scan_topics.mcap") + " --scan-topic /scan_rear", &out, &err),
      0)
      << err;
  EXPECT_NE(out.find("beams:        19"), std::string::npos) << out;
  ASSERT_EQ(RunHslam("info " + Fixture("truncated.mcap"), &out, &err), 0) << err;
  EXPECT_NE(err.find("truncated at byte"), std::string::npos) << err;
}

// Exit 2 and one line on stderr naming the file, for info and for the commands' opening.
TEST(BagRoundTripTest, BadBagsAreOneLineErrorsWithExitCodeTwo) {
  for (const char* name : {"two_scan_topics.mcap", "wrong_type.mcap", "bad_ranges.mcap",
                           "cdr_overrun.mcap", "unknown_compression.mcap"}) {
    SCOPED_TRACE(name);
    std::string out, err;
    EXPECT_EQ(RunHslam("info " + Fixture(name), &out, &err), 2);
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_EQ(err.rfind(Fixture(name) + ": ", 0), 0u) << err;
    std::unique_ptr<RecordedLog> log;
    const Status status = apps::OpenLogForMapping(Fixture(name), {}, {}, true, &log);
    EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
    EXPECT_EQ(status.message().rfind(Fixture(name) + ": ", 0), 0u) << status.message();
  }
}

}  // namespace
}  // namespace hslam
