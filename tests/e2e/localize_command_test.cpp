// `hslam localize` end to end (design §8; the README's Commands): tracking and global localization
// of a simulated office run in the simulator's world map, the outputs, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/trajectory_io.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;
using testing::WriteTextFile;

int CountLines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// Exit code 2 and exactly one line on stderr that contains `needle`.
void ExpectOneLineError(const std::string& arguments, const std::string& needle) {
  std::string out, err;
  EXPECT_EQ(RunHslam(arguments, &out, &err), 2) << arguments << "\n" << err;
  EXPECT_EQ(CountLines(err), 1) << err;
  EXPECT_NE(err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << err;
}

// A value of report.json (a number, true/false or null), as text.
std::string ReportValue(const std::string& report, const std::string& key) {
  const size_t at = report.find("\"" + key + "\": ");
  if (at == std::string::npos) return "";
  const size_t begin = at + key.size() + 4;
  return report.substr(begin, report.find_first_of(",\n", begin) - begin);
}

// Mean position error of `trajectory` against the ground truth (same scans, same order)
// from pose `first` on.
double MeanError(const Trajectory& trajectory, const Trajectory& truth, int first) {
  EXPECT_EQ(trajectory.size(), truth.size());
  double sum = 0.0;
  int count = 0;
  for (size_t k = first; k < std::min(trajectory.size(), truth.size()); ++k) {
    EXPECT_NEAR(trajectory[k].time_s, truth[k].time_s, 1e-6);
    sum +=
        std::hypot(trajectory[k].pose.x - truth[k].pose.x, trajectory[k].pose.y - truth[k].pose.y);
    ++count;
  }
  return count > 0 ? sum / count : 1e9;
}

class LocalizeCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(RunHslam("simulate --world office --seed 11 --out " + dir_.File("sim")), 0);
    ASSERT_TRUE(ReadTumTrajectory(dir_.File("sim/groundtruth.tum"), &truth_).ok());
    ASSERT_FALSE(truth_.empty());
  }
  std::string Log() const { return dir_.File("sim/log.clf"); }
  std::string Map() const { return dir_.File("sim/world.yaml"); }
  std::string InitialPose() const {
    char text[96];
    std::snprintf(text, sizeof(text), "%.6f,%.6f,%.6f", truth_[0].pose.x, truth_[0].pose.y,
                  truth_[0].pose.yaw);
    return text;
  }

  TemporaryDirectory dir_;
  Trajectory truth_;
};

TEST_F(LocalizeCommandTest, TracksTheRunAndWritesTheOutputs) {
  std::string out, err;
  ASSERT_EQ(RunHslam("localize " + Log() + " --map " + Map() + " --initial " + InitialPose() +
                         " --out " + dir_.File("a"),
                     &out, &err),
            0)
      << err;
  EXPECT_NE(out.find("converged after"), std::string::npos) << out;
  for (const char* name : {"trajectory.tum", "report.json", "map.png"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir_.File("a/") + name)) << name;
  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(dir_.File("a/trajectory.tum"), &trajectory).ok());
  ASSERT_EQ(trajectory.size(), truth_.size());  // one pose per scan, at its time
  EXPECT_LE(MeanError(trajectory, truth_, 50), 0.05);

  const std::string report = ReadTextFile(dir_.File("a/report.json"));
  EXPECT_EQ(ReportValue(report, "mode"), "\"tracking\"");
  EXPECT_EQ(ReportValue(report, "scans_processed"), std::to_string(truth_.size()));
  EXPECT_EQ(ReportValue(report, "particles"), "200");
  EXPECT_EQ(ReportValue(report, "converged"), "true");
  EXPECT_EQ(ReportValue(report, "converged_at_end"), "true");
  EXPECT_EQ(ReportValue(report, "relocalizations"), "0");
  for (const char* key : {"wall_time_s", "mean", "median", "max", "convergence_time_s",
                          "convergence_scan", "resamplings", "peak_memory_mib"})
    EXPECT_NE(ReportValue(report, key), "") << key << "\n" << report;
  EXPECT_GT(std::stoi(ReportValue(report, "resamplings")), 100);

  // The same input and seed give the same trajectory; --quiet prints nothing.
  ASSERT_EQ(RunHslam("localize " + Log() + " --map " + Map() + " --initial " + InitialPose() +
                         " --quiet --out " + dir_.File("b"),
                     &out, &err),
            0)
      << err;
  EXPECT_EQ(out, "");
  EXPECT_EQ(ReadTextFile(dir_.File("a/trajectory.tum")),
            ReadTextFile(dir_.File("b/trajectory.tum")));
}

TEST_F(LocalizeCommandTest, LaserMotionNeedsNoOdometry) {
  // The run's odometry zeroed in every laser line and its ODOM lines dropped: the wheel
  // odometry motion cannot follow it, laser odometry (PSM) can.
  std::istringstream in(ReadTextFile(Log()));
  std::ostringstream blind;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::vector<std::string> tokens;
    for (std::string token; fields >> token;) tokens.push_back(token);
    if (!tokens.empty() && tokens[0] == "ODOM") continue;
    if (!tokens.empty() && tokens[0] == "FLASER") {
      const size_t beams = std::stoul(tokens[1]);
      ASSERT_GT(tokens.size(), beams + 8);
      for (size_t k = beams + 2; k < beams + 8; ++k) tokens[k] = "0";
      line.clear();
      for (const std::string& token : tokens) line += (line.empty() ? "" : " ") + token;
    }
    blind << line << "\n";
  }
  WriteTextFile(dir_.File("blind.clf"), blind.str());
  const std::string run = "localize " + dir_.File("blind.clf") + " --map " + Map() + " --initial " +
                          InitialPose() + " --quiet";
  std::string out, err;
  ASSERT_EQ(RunHslam(run + " --motion laser --out " + dir_.File("laser"), &out, &err), 0) << err;
  ASSERT_EQ(RunHslam(run + " --motion odometry --out " + dir_.File("wheel"), &out, &err), 0) << err;
  Trajectory laser, wheel;
  ASSERT_TRUE(ReadTumTrajectory(dir_.File("laser/trajectory.tum"), &laser).ok());
  ASSERT_TRUE(ReadTumTrajectory(dir_.File("wheel/trajectory.tum"), &wheel).ok());
  const double laser_error = MeanError(laser, truth_, 50);
  const double wheel_error = MeanError(wheel, truth_, 50);
  std::printf("laser motion %.4f m, zeroed wheel odometry %.4f m\n", laser_error, wheel_error);
  // 0.069 m on this run (seed 11; 0.028 on seed 1), against 14.5 m with the zeroed odometry.
  EXPECT_LE(laser_error, 0.10);
  EXPECT_GT(wheel_error, 2.0 * laser_error);
  EXPECT_EQ(ReportValue(ReadTextFile(dir_.File("laser/report.json")), "motion"), "\"laser\"");
  EXPECT_EQ(ReportValue(ReadTextFile(dir_.File("wheel/report.json")), "motion"), "\"odometry\"");
}

TEST_F(LocalizeCommandTest, GlobalLocalizationConverges) {
  std::string out, err;
  ASSERT_EQ(RunHslam("localize " + Log() + " --map " + Map() + " --global --seed 5 --quiet --out " +
                         dir_.File("g"),
                     &out, &err),
            0)
      << err;
  const std::string report = ReadTextFile(dir_.File("g/report.json"));
  EXPECT_EQ(ReportValue(report, "mode"), "\"global\"");
  ASSERT_EQ(ReportValue(report, "converged"), "true") << report;
  const double convergence_s = std::stod(ReportValue(report, "convergence_time_s"));
  EXPECT_GT(convergence_s, 0.0);
  EXPECT_LT(convergence_s, 15.0);
  const int convergence_scan = std::stoi(ReportValue(report, "convergence_scan"));
  EXPECT_NEAR(truth_[convergence_scan].time_s - truth_[0].time_s, convergence_s, 1e-6);
  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(dir_.File("g/trajectory.tum"), &trajectory).ok());
  EXPECT_LE(MeanError(trajectory, truth_, convergence_scan), 0.10);
}

TEST_F(LocalizeCommandTest, ConfigFileAndSetAreLayeredUnderTheFlags) {
  WriteTextFile(dir_.File("mcl.yaml"), "localization:\n  particles: 80\n  seed: 3\n");
  const std::string run = "localize " + Log() + " --map " + Map() + " --initial " + InitialPose() +
                          " --quiet --config " + dir_.File("mcl.yaml") + " ";
  // --set wins over the file; the file's other keys stay; each assignment is recorded, and
  // larger update thresholds mean fewer filter updates (the defaults: 0.1 m, 0.05 rad).
  std::string out, err;
  ASSERT_EQ(RunHslam(run +
                         "--set localization.particles=60 --set localization.update_distance_m=0.5 "
                         "--set localization.update_angle_rad=0.5 --out " +
                         dir_.File("set"),
                     &out, &err),
            0)
      << err;
  const std::string set = ReadTextFile(dir_.File("set/report.json"));
  EXPECT_EQ(ReportValue(set, "particles"), "60") << set;
  EXPECT_EQ(ReportValue(set, "global_particles"), "20000") << set;
  EXPECT_EQ(ReportValue(set, "seed"), "3") << set;
  EXPECT_EQ(ReportValue(set, "config"), "\"" + dir_.File("mcl.yaml") + "\"") << set;
  EXPECT_NE(set.find("\"localization.particles=60\""), std::string::npos) << set;
  EXPECT_NE(set.find("\"localization.update_distance_m=0.5\""), std::string::npos) << set;
  EXPECT_NE(set.find("\"localization.update_angle_rad=0.5\""), std::string::npos) << set;

  // An explicit flag wins over the file and --set; --particles also sets the global count.
  ASSERT_EQ(RunHslam(run + "--set localization.particles=60 --particles 40 --seed 4 --out " +
                         dir_.File("flag"),
                     &out, &err),
            0)
      << err;
  const std::string flag = ReadTextFile(dir_.File("flag/report.json"));
  EXPECT_EQ(ReportValue(flag, "particles"), "40") << flag;
  EXPECT_EQ(ReportValue(flag, "global_particles"), "4000") << flag;
  EXPECT_EQ(ReportValue(flag, "seed"), "4") << flag;
  EXPECT_EQ(ReportValue(flag, "converged"), "true") << flag;
  const int set_updates = std::stoi(ReportValue(set, "updates"));
  const int flag_updates = std::stoi(ReportValue(flag, "updates"));
  EXPECT_GT(set_updates, 0);
  EXPECT_LT(2 * set_updates, flag_updates);
}

TEST_F(LocalizeCommandTest, BadConfigurationIsAOneLineError) {
  const std::string run =
      "localize " + Log() + " --map " + Map() + " --global --out " + dir_.File("o") + " ";
  ExpectOneLineError(run + "--set localization.no_such_key=1", "localization.no_such_key");
  ExpectOneLineError(run + "--set localization.particles=many", "localization.particles");
  ExpectOneLineError(run + "--set localization.particles", "KEY=VALUE");
  ExpectOneLineError(run + "--set localization=1", "'localization' is a section");
  ExpectOneLineError(run + "--set localization.particles=0", "particles");
  ExpectOneLineError(run + "--config " + dir_.File("missing.yaml"), "missing.yaml");
  WriteTextFile(dir_.File("typo.yaml"), "localization:\n  partcles: 5\n");
  ExpectOneLineError(run + "--config " + dir_.File("typo.yaml"), "localization.partcles");
  WriteTextFile(dir_.File("type.yaml"), "localization:\n  seed: soon\n");
  ExpectOneLineError(run + "--config " + dir_.File("type.yaml"), "localization.seed");
  EXPECT_FALSE(std::filesystem::exists(dir_.File("o")));
}

TEST_F(LocalizeCommandTest, BadArgumentsAreOneLineErrors) {
  const std::string run = "localize " + Log() + " --out " + dir_.File("o") + " ";
  ExpectOneLineError(run + "--map " + Map(), "exactly one of --initial and --global");
  ExpectOneLineError(run + "--map " + Map() + " --global --initial 1,2,0",
                     "exactly one of --initial and --global");
  for (const char* pose : {"1,2", "1,2,3,4", "a,b,c", "1;2;3", "1,2,nan"})
    ExpectOneLineError(run + "--map " + Map() + " --initial '" + pose + "'",
                       "--initial needs x,y,theta");
  // A start off the map: 1 km away.
  ExpectOneLineError(run + "--map " + Map() + " --initial 1000,1000,0", "lies outside the map");
  ExpectOneLineError(run + "--map " + Map() + " --global --particles 0", "--particles");
  ExpectOneLineError(run + "--map " + Map() + " --global --particles many", "--particles");
  ExpectOneLineError(run + "--global", "--map");
  ExpectOneLineError(run + "--map " + Map() + " --global --motion wheels", "--motion");

  ExpectOneLineError(run + "--global --map " + dir_.File("missing.yaml"), "missing.yaml");
  WriteTextFile(dir_.File("bad.yaml"), "image: world.pgm\nresolution: [0.05\n");
  ExpectOneLineError(run + "--global --map " + dir_.File("bad.yaml"), "bad.yaml");
  WriteTextFile(dir_.File("sim/noorigin.yaml"),
                "image: world.pgm\nresolution: 0.05\noccupied_thresh: 0.65\n"
                "free_thresh: 0.196\nnegate: 0\n");
  ExpectOneLineError(run + "--global --map " + dir_.File("sim/noorigin.yaml"), "origin");
  // A map that is all wall: no free pixel to localize in.
  WriteTextFile(dir_.File("sim/negated.yaml"),
                "image: world.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\n"
                "free_thresh: 0.196\nnegate: 1\nmode: raw\n");
  ExpectOneLineError(run + "--global --map " + dir_.File("sim/negated.yaml"), "negated.yaml");

  ExpectOneLineError("localize " + dir_.File("missing.clf") + " --map " + Map() +
                         " --global --out " + dir_.File("o"),
                     "missing.clf");
  // A log without odometry cannot be localized with the odometry motion model.
  WriteTextFile(dir_.File("laser_only.clf"),
                "RAWLASER1 0 -1.5707963 3.1415926 0.0174533 30 0.01 0 3 1 2 3 0 4.0 host 4.0\n");
  ExpectOneLineError("localize " + dir_.File("laser_only.clf") + " --map " + Map() +
                         " --global --out " + dir_.File("o"),
                     "no odometry");
  EXPECT_FALSE(std::filesystem::exists(dir_.File("o")));
  // ... laser odometry needs none.
  std::string out, err;
  EXPECT_EQ(RunHslam("localize " + dir_.File("laser_only.clf") + " --map " + Map() +
                         " --global --motion laser --quiet --out " + dir_.File("l"),
                     &out, &err),
            0)
      << err;
}

}  // namespace
}  // namespace hslam
