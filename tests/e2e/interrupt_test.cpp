// Ctrl-C during `hslam map`: the run stops, writes the map, trajectory and report of the
// scans so far (report marked partial) and exits with 128 + the signal (130, 143).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "core/trajectory_io.h"
#include "mapping/map_io.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::TemporaryDirectory;

// Starts hslam with `arguments` (progress lines on, stderr to `stderr_path`), sends
// `signal_number` once the first progress line shows that scans are being processed (or
// after 120 s), and returns the exit status as waitpid reports it.
int RunAndSignal(const std::vector<std::string>& arguments, const std::string& stderr_path,
                 int signal_number) {
  std::vector<char*> argv;
  const std::string binary = testing::HslamBinary();
  argv.push_back(const_cast<char*>(binary.c_str()));
  for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("HSLAM_PROGRESS_INTERVAL_S", "0", 1);
    if (FILE* err = std::freopen(stderr_path.c_str(), "w", stderr); err == nullptr) _exit(126);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline &&
         testing::ReadTextFile(stderr_path).find(" scans (") == std::string::npos)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, signal_number);
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

void ExpectPartialOutputs(const std::string& dir) {
  for (const char* name : {"trajectory.tum", "map.pgm", "map.yaml", "map.png", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + name)) << name;
  const std::string report = testing::ReadTextFile(dir + "/report.json");
  EXPECT_NE(report.find("\"partial\": true"), std::string::npos) << report;
  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(dir + "/trajectory.tum", &trajectory).ok());
  EXPECT_GT(trajectory.size(), 0u);      // the signal came while scans were processed
  EXPECT_LT(trajectory.size(), 13631u);  // stopped before the end of the log
  mapping::MapImage map;
  EXPECT_TRUE(mapping::ReadMapFiles(dir + "/map.yaml", &map).ok());
  // No temporary files are left behind.
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(InterruptTest, SigintWritesPartialOutputsOfTheFrontend) {
  HSLAM_REQUIRE_DATA("radish/intel.clf.bz2", log_path);
  TemporaryDirectory dir;
  const int status =
      RunAndSignal({"map", log_path, "--method", "frontend", "--out", dir.File("run")},
                   dir.File("stderr.txt"), SIGINT);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  ExpectPartialOutputs(dir.File("run"));
}

TEST(InterruptTest, SigtermWritesPartialOutputsOfLaserOnlyFrontend) {
  HSLAM_REQUIRE_DATA("radish/intel.clf.bz2", log_path);
  TemporaryDirectory dir;
  const int status = RunAndSignal(
      {"map", log_path, "--method", "frontend", "--motion", "laser", "--out", dir.File("run")},
      dir.File("stderr.txt"), SIGTERM);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 143);
  ExpectPartialOutputs(dir.File("run"));
}

// localize too: the poses so far, the map with them, the report marked partial.
TEST(InterruptTest, SigintWritesPartialOutputsOfLocalize) {
  TemporaryDirectory dir;
  ASSERT_EQ(testing::RunHslam("simulate --world office --laps 5 --seed 3 --out " + dir.File("sim")),
            0);
  const int status =
      RunAndSignal({"localize", dir.File("sim/log.clf"), "--map", dir.File("sim/world.yaml"),
                    "--initial", "0,0,0", "--out", dir.File("run")},
                   dir.File("stderr.txt"), SIGINT);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << testing::ReadTextFile(dir.File("stderr.txt"));
  for (const char* name : {"trajectory.tum", "map.png", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir.File("run/") + name)) << name;
  EXPECT_NE(testing::ReadTextFile(dir.File("run/report.json")).find("\"partial\": true"),
            std::string::npos);
  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(dir.File("run/trajectory.tum"), &trajectory).ok());
  Trajectory truth;
  ASSERT_TRUE(ReadTumTrajectory(dir.File("sim/groundtruth.tum"), &truth).ok());
  EXPECT_GT(trajectory.size(), 0u);
  EXPECT_LT(trajectory.size(), truth.size());
}

}  // namespace
}  // namespace hslam
