// The CARMEN -> MCAP round trip (tests/fixtures/bag/carmen_to_mcap.js on a simulated office
// slice) and bad bags through the command line.
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;

std::string Fixture(const std::string& name) {
  return std::string(HSLAM_BAG_FIXTURE_DIR) + "/" + name;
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

// localize and refine --log read the bag through the same call (ReadLogForMapping).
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

// Exit 2 and one line on stderr naming the file, for info and for map (ReadLogForMapping).
TEST(BagRoundTripTest, BadBagsAreOneLineErrorsWithExitCodeTwo) {
  TemporaryDirectory dir;
  for (const char* name : {"two_scan_topics.mcap", "wrong_type.mcap", "bad_ranges.mcap",
                           "cdr_overrun.mcap", "unknown_compression.mcap"}) {
    for (const std::string command : {"info ", "map "}) {
      SCOPED_TRACE(command + name);
      std::string out, err;
      const std::string extra = command == "map " ? " --out " + dir.File("o") : "";
      EXPECT_EQ(RunHslam(command + Fixture(name) + extra, &out, &err), 2);
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
      EXPECT_EQ(err.rfind(Fixture(name) + ": ", 0), 0u) << err;
    }
  }
}

}  // namespace
}  // namespace hslam
