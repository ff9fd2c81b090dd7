// Ctrl-C during `hslam map`: the run stops, writes the map, trajectory and report of the
// scans so far (report marked partial) and exits with 130.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "core/trajectory_io.h"
#include "mapping/map_io.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::TemporaryDirectory;

// Starts hslam with `arguments`, sends `signal_number` after `delay`, returns the exit
// status as waitpid reports it.
int RunAndSignal(const std::vector<std::string>& arguments, std::chrono::milliseconds delay,
                 int signal_number) {
  std::vector<char*> argv;
  const std::string binary = testing::HslamBinary();
  argv.push_back(const_cast<char*>(binary.c_str()));
  for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  std::this_thread::sleep_for(delay);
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
      RunAndSignal({"map", log_path, "--method", "frontend", "--quiet", "--out", dir.File("run")},
                   std::chrono::milliseconds(4000), SIGINT);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  ExpectPartialOutputs(dir.File("run"));
}

TEST(InterruptTest, SigtermWritesPartialOutputsOfLaserOnlyFrontend) {
  HSLAM_REQUIRE_DATA("radish/intel.clf.bz2", log_path);
  TemporaryDirectory dir;
  const int status = RunAndSignal({"map", log_path, "--method", "frontend", "--motion", "laser",
                                   "--quiet", "--out", dir.File("run")},
                                  std::chrono::milliseconds(3000), SIGTERM);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  ExpectPartialOutputs(dir.File("run"));
}

}  // namespace
}  // namespace hslam
