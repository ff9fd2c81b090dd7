// End-to-end tests of `hslam simulate` (the README's Commands): the files it writes, determinism
// per seed, and the exit code 2 with a one-line reason on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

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
  ExpectUsageError("simulate --world office --laser lms999" + out, "lms999");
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

TEST(SimulateCommandTest, BadLaserOdometryAndThinningValuesExitWithCode2AndOneLine) {
  TemporaryDirectory dir;
  const std::string office = "simulate --world office --out " + dir.File("x");
  for (const auto& [arguments, word] : std::vector<std::pair<std::string, std::string>>{
           {" --laser-rate 3", "--laser-rate"},
           {" --laser-rate 0", "--laser-rate"},
           {" --laser-rate 200", "--laser-rate"},
           {" --laser-rate fast", "--laser-rate"},
           {" --range-step -0.05", "--range-step"},
           {" --range-step 2", "--range-step"},
           {" --turn-gain-error -1", "--turn-gain-error"},
           {" --turn-gain-error 1.5", "--turn-gain-error"},
           {" --heading-drift nan", "--heading-drift"},
           {" --heading-drift 90", "--heading-drift"},
           {" --heading-walk -0.3", "--heading-walk"},
           {" --heading-bumps -1", "--heading-bumps"},
           {" --heading-bump-deg 120", "--heading-bump-deg"},
           {" --heading-bump-deg x", "--heading-bump-deg"},
           {" --scan-spacing -1", "--scan-spacing"},
           {" --scan-angle -20", "--scan-angle"},
           {" --scan-angle inf", "--scan-angle"},
       }) {
    ExpectUsageError(office + arguments, word);
  }
  ExpectUsageError("simulate --world random --resolution 0.1 --out " + dir.File("x"),
                   "--resolution");
  ExpectUsageError("simulate --world random --seed x --out " + dir.File("x"), "--seed");
  EXPECT_FALSE(std::filesystem::exists(dir.File("x")));
}

TEST(SimulateCommandTest, HelpDocumentsEveryOption) {
  std::string out;
  ASSERT_EQ(RunHslam("simulate --help", &out), 0);
  for (const char* option : {"--world",
                             "--out",
                             "--laser",
                             "--laser-rate",
                             "--range-step",
                             "--odometry-error",
                             "--turn-gain-error",
                             "--heading-drift",
                             "--heading-walk",
                             "--heading-bumps",
                             "--heading-bump-deg",
                             "--scan-spacing",
                             "--scan-angle",
                             "--imu",
                             "--seed",
                             "--laps",
                             "--resolution",
                             "--waypoints",
                             "random",
                             "lms291"}) {
    EXPECT_NE(out.find(option), std::string::npos) << option;
  }
}

TEST(SimulateCommandTest, RandomWorldIsByteIdenticalPerSeedAndDiffersBetweenSeeds) {
  TemporaryDirectory dir;
  // A sparse log (1 Hz, a scan every 5 m) keeps this quick; the world is the full one.
  const std::string options = " --laser lms291 --laser-rate 1 --scan-spacing 5 --scan-angle 45";
  for (const char* run : {"a", "b", "c"}) {
    const std::string seed = std::string(run) == "c" ? "3" : "2";
    std::string err;
    ASSERT_EQ(
        RunHslam("simulate --world random --seed " + seed + options + " --out " + dir.File(run),
                 nullptr, &err),
        0)
        << err;
  }
  for (const char* name : {"log.clf", "groundtruth.tum", "world.pgm", "world.yaml"}) {
    const std::string a = ReadTextFile(dir.File("a") + "/" + name);
    EXPECT_FALSE(a.empty()) << name;
    EXPECT_TRUE(a == ReadTextFile(dir.File("b") + "/" + name)) << name;
    if (std::string(name) != "world.yaml") {
      EXPECT_FALSE(a == ReadTextFile(dir.File("c") + "/" + name)) << name;
    }
  }
  const std::string log = ReadTextFile(dir.File("a") + "/log.clf");
  EXPECT_NE(log.find("PARAM hslam_sim_world random"), std::string::npos);
  EXPECT_NE(log.find("PARAM hslam_sim_scan_spacing 5"), std::string::npos);
  // Hundreds of metres of route: at 5 m a scan, well over 60 scans.
  EXPECT_GT(CountLines(ReadTextFile(dir.File("a") + "/groundtruth.tum")), 60);
}

TEST(SimulateCommandTest, ThinnedLms291LogHasOneOdometryReadingPerScan) {
  TemporaryDirectory dir;
  std::string out;
  std::string err;
  ASSERT_EQ(RunHslam("simulate --world office --laser lms291 --scan-spacing 1 --scan-angle 20 "
                     "--range-step 0.05 --turn-gain-error 0.02 --heading-drift 0.05 "
                     "--heading-walk 0.3 --heading-bumps 2 --heading-bump-deg 1.5 --out " +
                         dir.File("run"),
                     &out, &err),
            0)
      << err;
  const std::string log = ReadTextFile(dir.File("run") + "/log.clf");
  size_t lasers = 0;
  size_t odometry = 0;
  for (size_t at = log.find("\nFLASER 361 "); at != std::string::npos;
       at = log.find("\nFLASER 361 ", at + 1))
    ++lasers;
  for (size_t at = log.find("\nODOM "); at != std::string::npos; at = log.find("\nODOM ", at + 1))
    ++odometry;
  EXPECT_GT(lasers, 100u);  // ~146 m of route at a scan a metre, plus the turns
  EXPECT_LT(lasers, 400u);
  EXPECT_EQ(odometry, lasers);
  EXPECT_EQ(static_cast<size_t>(CountLines(ReadTextFile(dir.File("run") + "/groundtruth.tum"))),
            lasers + 1);
  for (const char* param :
       {"PARAM hslam_sim_range_step 0.05", "PARAM hslam_sim_turn_gain_error 0.02",
        "PARAM hslam_sim_heading_drift_deg_per_m 0.05",
        "PARAM hslam_sim_heading_walk_deg_per_sqrt_m 0.3",
        "PARAM hslam_sim_heading_bumps_per_100m 2", "PARAM hslam_sim_heading_bump_deg 1.5",
        "PARAM hslam_sim_scan_angle_deg 20"}) {
    EXPECT_NE(log.find(param), std::string::npos) << param;
  }
}

}  // namespace
}  // namespace hslam
