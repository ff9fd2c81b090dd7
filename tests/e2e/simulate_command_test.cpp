// End-to-end tests of `hslam simulate` (SPEC §3): the files it writes, determinism per
// seed, and the exit code 2 with a one-line reason on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;

int CountLines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// Runs a command expected to fail on bad input: exit 2, one line on stderr naming `word`.
void ExpectUsageError(const std::string& arguments, const std::string& word) {
  std::string out;
  std::string err;
  EXPECT_EQ(RunHslam(arguments, &out, &err), 2) << arguments;
  EXPECT_EQ(CountLines(err), 1) << err;
  EXPECT_NE(err.find(word), std::string::npos) << err;
}

TEST(SimulateCommandTest, WritesTheLogGroundTruthAndWorldMap) {
  TemporaryDirectory dir;
  const std::string out_dir = dir.File("run");
  std::string out;
  std::string err;
  ASSERT_EQ(RunHslam("simulate --world office --out " + out_dir + " --seed 3", &out, &err), 0)
      << err;
  for (const char* name : {"log.clf", "groundtruth.tum", "world.pgm", "world.yaml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(out_dir + "/" + name)) << name;
    EXPECT_GT(std::filesystem::file_size(out_dir + "/" + name), 100u) << name;
  }
  EXPECT_NE(out.find("scans"), std::string::npos) << out;
  EXPECT_NE(out.find("log.clf"), std::string::npos) << out;
  // One ground-truth pose per laser message, beside a '#' header.
  const std::string log = ReadTextFile(out_dir + "/log.clf");
  const std::string groundtruth = ReadTextFile(out_dir + "/groundtruth.tum");
  size_t lasers = 0;
  for (size_t at = log.find("\nFLASER "); at != std::string::npos;
       at = log.find("\nFLASER ", at + 1))
    ++lasers;
  EXPECT_GT(lasers, 3000u);
  EXPECT_EQ(static_cast<size_t>(CountLines(groundtruth)), lasers + 1);
  EXPECT_NE(log.find("\nODOM "), std::string::npos);
  const std::string yaml = ReadTextFile(out_dir + "/world.yaml");
  EXPECT_NE(yaml.find("world.pgm"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("0.05"), std::string::npos) << yaml;
  EXPECT_EQ(ReadTextFile(out_dir + "/world.pgm").substr(0, 2), "P5");
}

TEST(SimulateCommandTest, SameSeedGivesByteIdenticalFiles) {
  TemporaryDirectory dir;
  for (const char* run : {"a", "b", "c"}) {
    const std::string seed = std::string(run) == "c" ? "4" : "3";
    ASSERT_EQ(RunHslam("simulate --world office --imu --out " + dir.File(run) + " --seed " + seed),
              0);
  }
  const std::string log_a = ReadTextFile(dir.File("a") + "/log.clf");
  EXPECT_FALSE(log_a.empty());
  EXPECT_NE(log_a.find("\nIMU "), std::string::npos);
  EXPECT_TRUE(log_a == ReadTextFile(dir.File("b") + "/log.clf"));
  EXPECT_TRUE(ReadTextFile(dir.File("a") + "/groundtruth.tum") ==
              ReadTextFile(dir.File("b") + "/groundtruth.tum"));
  EXPECT_FALSE(log_a == ReadTextFile(dir.File("c") + "/log.clf"));
}

TEST(SimulateCommandTest, ImageWorldDrivesTheGivenWaypoints) {
  TemporaryDirectory dir;
  ASSERT_EQ(RunHslam("simulate --world corridor-loop --out " + dir.File("loop")), 0);
  // The written world.pgm has its origin at (-0.5, -0.5); read back as an image, its
  // origin is (0, 0), so the corridor at y = 6 is at y = 6.5.
  testing::WriteTextFile(dir.File("route.txt"), "# start, then the route\n10.5 6.5\n30.5 6.5\n\n");
  std::string out;
  std::string err;
  ASSERT_EQ(RunHslam("simulate --world " + dir.File("loop") + "/world.pgm --waypoints " +
                         dir.File("route.txt") + " --laser urg04lx --out " + dir.File("image"),
                     &out, &err),
            0)
      << err;
  const std::string groundtruth = ReadTextFile(dir.File("image") + "/groundtruth.tum");
  EXPECT_GT(CountLines(groundtruth), 300);  // 20 m at 0.5 m/s, 10 Hz
  ExpectUsageError("simulate --world " + dir.File("loop") + "/world.pgm --out " + dir.File("x"),
                   "--waypoints");
  testing::WriteTextFile(dir.File("bad.txt"), "10.5 6.5\nten 6.5\n");
  ExpectUsageError("simulate --world " + dir.File("loop") + "/world.pgm --waypoints " +
                       dir.File("bad.txt") + " --out " + dir.File("x"),
                   "bad.txt:2");
}

TEST(SimulateCommandTest, BadValuesExitWithCode2AndOneLine) {
  TemporaryDirectory dir;
  const std::string out = " --out " + dir.File("x");
  ExpectUsageError("simulate --world office --laser lms291" + out, "lms291");
  ExpectUsageError("simulate --world warehouse" + out, "warehouse");
  ExpectUsageError("simulate --world office --odometry-error abc" + out, "--odometry-error");
  ExpectUsageError("simulate --world office --laps 0" + out, "laps");
  ExpectUsageError("simulate --world office --seed -3" + out, "--seed");
  ExpectUsageError(
      "simulate --world " + dir.File("missing.png") + " --waypoints " + dir.File("w.txt") + out,
      "missing.png");
  ExpectUsageError("simulate --out " + dir.File("x"), "--world");
  EXPECT_FALSE(std::filesystem::exists(dir.File("x")));
}

}  // namespace
}  // namespace hslam
