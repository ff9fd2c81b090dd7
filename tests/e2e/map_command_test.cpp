// `hslam map` end to end: the outputs of the README's Commands exist, are readable and agree with
// the log.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/trajectory_io.h"
#include "mapping/map_io.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::CorridorLog;
using testing::JsonNumber;
using testing::RunHslam;
using testing::TemporaryDirectory;

TEST(MapCommandTest, OdometryMethodWritesAllOutputs) {
  TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("log.clf"), CorridorLog(60));
  std::string out, err;
  ASSERT_EQ(RunHslam("map " + dir.File("log.clf") + " --method odometry --out " + dir.File("run"),
                     &out, &err),
            0)
      << err;
  for (const char* name : {"trajectory.tum", "map.pgm", "map.yaml", "map.png", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir.File("run/") + name)) << name;

  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(dir.File("run/trajectory.tum"), &trajectory).ok());
  ASSERT_EQ(trajectory.size(), 60u);  // one pose per scan, at its timestamp
  EXPECT_NEAR(trajectory[0].time_s, 10.0, 1e-6);
  EXPECT_NEAR(trajectory[59].pose.x, 1.0 + 0.05 * 59, 1e-6);

  mapping::MapImage map;
  ASSERT_TRUE(mapping::ReadMapFiles(dir.File("run/map.yaml"), &map).ok());
  EXPECT_DOUBLE_EQ(map.resolution_m, 0.05);
  // The wall at y = 0 under the robot's path is occupied (0), the corridor middle free.
  const auto pixel = [&](double x, double y) {
    const int col = static_cast<int>((x - map.origin.x) / map.resolution_m);
    const int row = map.image.rows - 1 - static_cast<int>((y - map.origin.y) / map.resolution_m);
    return static_cast<int>(map.image.at<unsigned char>(row, col));
  };
  EXPECT_EQ(pixel(3.0, 0.02), 0);
  EXPECT_EQ(pixel(3.0, 3.98), 0);
  EXPECT_EQ(pixel(3.0, 1.0), 254);

  const std::string report = testing::ReadTextFile(dir.File("run/report.json"));
  for (const char* key :
       {"\"scans_read\": 60", "\"scans_processed\": 60", "\"wall_time_s\"", "\"ms_per_scan\"",
        "\"peak_memory_mib\"", "\"loop_closures\"", "\"resamplings\"", "\"method\": \"odometry\""})
    EXPECT_NE(report.find(key), std::string::npos) << key << "\n" << report;
}

// Same input and options give byte-identical outputs (report.json holds timings and is
// left out).
TEST(MapCommandTest, PsmRunsAreDeterministic) {
  TemporaryDirectory dir;
  ASSERT_EQ(RunHslam("simulate --world office --seed 4 --out " + dir.File("sim")), 0);
  for (const char* run : {"a", "b"}) {
    std::string err;
    ASSERT_EQ(
        RunHslam("map " + dir.File("sim/log.clf") + " --method psm --quiet --out " + dir.File(run),
                 nullptr, &err),
        0)
        << err;
  }
  for (const char* name : {"trajectory.tum", "map.pgm", "map.yaml", "map.png"}) {
    const std::string a = testing::ReadTextFile(dir.File("a/") + name);
    EXPECT_FALSE(a.empty()) << name;
    EXPECT_EQ(a, testing::ReadTextFile(dir.File("b/") + name)) << name;
  }
}

// The simulator's +10 % left wheel counts metres 5 % long: the report shows the odometry
// calibration's estimate (1 / 1.05), and none when it is turned off.
TEST(MapCommandTest, ReportsTheOdometryCalibration) {
  TemporaryDirectory dir;
  ASSERT_EQ(RunHslam("simulate --world office --out " + dir.File("sim")), 0);
  std::string err;
  ASSERT_EQ(
      RunHslam("map " + dir.File("sim/log.clf") + " --method psm --quiet --out " + dir.File("on"),
               nullptr, &err),
      0)
      << err;
  const std::string on = testing::ReadTextFile(dir.File("on/report.json"));
  EXPECT_NEAR(JsonNumber(on, {"odometry_scale"}), 1.0 / 1.05, 0.01) << on;
  EXPECT_GT(JsonNumber(on, {"calibration_samples"}), 100.0) << on;
  ASSERT_EQ(RunHslam("map " + dir.File("sim/log.clf") +
                         " --method psm --quiet --set laser_odometry.calibration.enabled=false "
                         "--out " +
                         dir.File("off"),
                     nullptr, &err),
            0)
      << err;
  const std::string off = testing::ReadTextFile(dir.File("off/report.json"));
  EXPECT_EQ(off.find("odometry_scale"), std::string::npos) << off;
}

TEST(MapCommandTest, UnavailableOrUnknownMethodIsAUsageError) {
  TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("log.clf"), CorridorLog(3));
  std::string err;
  EXPECT_EQ(RunHslam("map " + dir.File("log.clf") + " --method magic --out " + dir.File("o"),
                     nullptr, &err),
            2);
  EXPECT_NE(err.find("unknown --method 'magic'"), std::string::npos) << err;
}

TEST(MapCommandTest, LogWithoutOdometryIsRefusedByTheOdometryMethod) {
  TemporaryDirectory dir;
  testing::WriteTextFile(
      dir.File("log.clf"),
      "RAWLASER1 0 -1.5707963 3.1415926 0.0174533 30 0.01 0 3 1 2 3 0 4.0 host 4.0\n");
  std::string err;
  EXPECT_EQ(RunHslam("map " + dir.File("log.clf") + " --method odometry --out " + dir.File("o"),
                     nullptr, &err),
            2);
  EXPECT_NE(err.find("no odometry"), std::string::npos) << err;
}

TEST(MapCommandTest, IntelOdometryReproducesThePublishedRelationError) {
  HSLAM_REQUIRE_DATA("radish/intel.clf.bz2", log_path);
  HSLAM_REQUIRE_DATA("radish/intel.relations", relations_path);
  TemporaryDirectory dir;
  std::string out, err;
  ASSERT_EQ(
      RunHslam("map " + log_path + " --method odometry --quiet --out " + dir.File("o"), &out, &err),
      0)
      << err;
  ASSERT_EQ(RunHslam("evaluate --trajectory " + dir.File("o/trajectory.tum") + " --relations " +
                         relations_path,
                     &out, &err),
            0)
      << err;
  // Published raw-odometry score: 7.37 m / 39.2 deg (within 1 %).
  const size_t all = out.find("all:");
  ASSERT_NE(all, std::string::npos) << out;
  double trans = 0, trans_std = 0, rot = 0;
  ASSERT_EQ(
      std::sscanf(out.c_str() + all, "all: trans %lf ± %lf m rot %lf", &trans, &trans_std, &rot), 3)
      << out;
  EXPECT_NEAR(trans, 7.37, 0.0737);
  EXPECT_NEAR(rot, 39.2, 0.392);
}

}  // namespace
}  // namespace hslam

namespace hslam {
namespace {

TEST(MapCommandFrontendTest, WritesOutputsAndFilterStatistics) {
  TemporaryDirectory dir;
  ASSERT_EQ(RunHslam("simulate --world office --seed 2 --imu --out " + dir.File("sim")), 0);
  std::string out, err;
  ASSERT_EQ(RunHslam("map " + dir.File("sim/log.clf") +
                         " --method frontend --particles 20 --motion imu-psm --quiet --out " +
                         dir.File("run"),
                     &out, &err),
            0)
      << err;
  for (const char* name : {"trajectory.tum", "map.pgm", "map.yaml", "map.png", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir.File("run/") + name)) << name;
  Trajectory estimate, truth;
  ASSERT_TRUE(ReadTumTrajectory(dir.File("run/trajectory.tum"), &estimate).ok());
  ASSERT_TRUE(ReadTumTrajectory(dir.File("sim/groundtruth.tum"), &truth).ok());
  EXPECT_EQ(estimate.size(), truth.size());
  const std::string report = testing::ReadTextFile(dir.File("run/report.json"));
  for (const char* key :
       {"\"method\": \"frontend\"", "\"motion\": \"imu-psm\"", "\"particles\": 20",
        "\"map_mode\": \"weighted\"", "\"measurement\": \"energy\"", "\"effective_sample_size\"",
        "\"updates\""})
    EXPECT_NE(report.find(key), std::string::npos) << key << "\n" << report;
}

TEST(MapCommandFrontendTest, BadFilterOptionsAreUsageErrors) {
  TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("log.clf"), CorridorLog(3));
  const std::string base = "map " + dir.File("log.clf") + " --out " + dir.File("o") + " ";
  std::string err;
  EXPECT_EQ(RunHslam(base + "--method frontend --map-mode sparse", nullptr, &err), 2);
  EXPECT_NE(err.find("unknown --map-mode 'sparse'"), std::string::npos) << err;
  EXPECT_EQ(RunHslam(base + "--method frontend --measurement psychic", nullptr, &err), 2);
  EXPECT_NE(err.find("unknown --measurement"), std::string::npos) << err;
  EXPECT_EQ(RunHslam(base + "--method frontend --particles 0", nullptr, &err), 2);
  EXPECT_EQ(RunHslam(base + "--method psm --motion imu-velocity", nullptr, &err), 2);
  EXPECT_NE(err.find("needs --method hybrid or frontend"), std::string::npos) << err;
  // The corridor log has no IMU messages.
  EXPECT_EQ(RunHslam(base + "--method frontend --motion imu-velocity", nullptr, &err), 2);
  EXPECT_NE(err.find("no IMU"), std::string::npos) << err;
}

}  // namespace
}  // namespace hslam

namespace hslam {
namespace {

TEST(MapCommandConfigTest, ConfigFileAndSetOverridesReachTheRun) {
  TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("log.clf"), CorridorLog(60));
  const std::string base = "map " + dir.File("log.clf") + " --method frontend --quiet ";
  std::string err;
  testing::WriteTextFile(dir.File("bad.yaml"), "frontend:\n  particles:\n    cuont: 7\n");
  EXPECT_EQ(RunHslam(base + "--config " + dir.File("bad.yaml") + " --out " + dir.File("o"), nullptr,
                     &err),
            2);
  EXPECT_NE(err.find("bad.yaml:3:5: unknown key 'frontend.particles.cuont'"), std::string::npos)
      << err;
  EXPECT_EQ(RunHslam(base + "--set frontend.energy_c=abc --out " + dir.File("o"), nullptr, &err),
            2);
  EXPECT_NE(err.find("frontend.energy_c"), std::string::npos) << err;

  testing::WriteTextFile(dir.File("good.yaml"), "frontend:\n  particles:\n    count: 9\n");
  ASSERT_EQ(RunHslam(base + "--config " + dir.File("good.yaml") +
                         " --set frontend.particles.count=7 --out " + dir.File("set"),
                     nullptr, &err),
            0)
      << err;
  std::string report = testing::ReadTextFile(dir.File("set/report.json"));
  EXPECT_NE(report.find("\"particles\": 7"), std::string::npos) << report;
  EXPECT_NE(report.find("\"config\": \"" + dir.File("good.yaml") + "\""), std::string::npos)
      << report;
  EXPECT_NE(report.find("\"frontend.particles.count=7\""), std::string::npos) << report;
  // An explicit flag wins over the file and --set.
  ASSERT_EQ(
      RunHslam(base + "--config " + dir.File("good.yaml") +
                   " --set frontend.particles.count=7 --particles 5 --out " + dir.File("flag"),
               nullptr, &err),
      0)
      << err;
  report = testing::ReadTextFile(dir.File("flag/report.json"));
  EXPECT_NE(report.find("\"particles\": 5"), std::string::npos) << report;
  // The dumped defaults give the same trajectory as no configuration at all.
  std::string dump;
  ASSERT_EQ(RunHslam("config --dump", &dump, &err), 0) << err;
  testing::WriteTextFile(dir.File("default.yaml"), dump);
  ASSERT_EQ(RunHslam(base + "--out " + dir.File("plain"), nullptr, &err), 0) << err;
  ASSERT_EQ(
      RunHslam(base + "--config " + dir.File("default.yaml") + " --out " + dir.File("default"),
               nullptr, &err),
      0)
      << err;
  EXPECT_EQ(testing::ReadTextFile(dir.File("plain/trajectory.tum")),
            testing::ReadTextFile(dir.File("default/trajectory.tum")));
}

// stderr is a file here, not a terminal: plain progress lines, every
// HSLAM_PROGRESS_INTERVAL_S seconds (0: after every scan); none with --quiet.
TEST(MapCommandConfigTest, ProgressLinesOnStderrUnlessQuiet) {
  TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("log.clf"), CorridorLog(60));
  const std::string base = "map " + dir.File("log.clf") + " --method psm --out " + dir.File("o");
  std::string out, err;
  ASSERT_EQ(setenv("HSLAM_PROGRESS_INTERVAL_S", "0", 1), 0);
  const int code = RunHslam(base, &out, &err);
  std::string quiet_out, quiet_err;
  const int quiet_code = RunHslam(base + " --quiet", &quiet_out, &quiet_err);
  unsetenv("HSLAM_PROGRESS_INTERVAL_S");
  ASSERT_EQ(code, 0) << err;
  EXPECT_NE(err.find("hslam map: 30/60 scans (50 %), "), std::string::npos) << err;
  EXPECT_NE(err.find("scans/s, ETA "), std::string::npos) << err;
  EXPECT_NE(out.find("wrote " + dir.File("o")), std::string::npos) << out;
  EXPECT_EQ(quiet_code, 0);
  EXPECT_EQ(quiet_err, "");
  EXPECT_EQ(quiet_out, "");
  // At the default interval (10 s) a short run prints no progress.
  ASSERT_EQ(RunHslam(base, nullptr, &err), 0);
  EXPECT_EQ(err.find("scans/s"), std::string::npos) << err;
  // --verbose says what was read and how it is mapped.
  ASSERT_EQ(RunHslam(base + " --verbose", nullptr, &err), 0);
  EXPECT_NE(err.find("hslam map: read " + dir.File("log.clf") + ": 60 front-laser scans"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("hslam map: method psm, motion odometry"), std::string::npos) << err;
  EXPECT_EQ(RunHslam(base + " --verbose --quiet", nullptr, &err), 2);
}

}  // namespace
}  // namespace hslam
