// SIGINT and SIGTERM to the hslam binary (apps/interrupt): partial outputs, written once,
// whatever the number of signals; nothing that looks like a result when no scan was placed.
#include "apps/interrupt.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <string>

#include "core/trajectory_io.h"
#include "tests/testing/test_support.h"

namespace hslam::apps {
namespace {

using testing::ReadTextFile;
using testing::TemporaryDirectory;

int Count(const std::string& text, const std::string& needle) {
  int count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
    ++count;
  return count;
}

// `timeout` signals the child and then its process group; Ctrl-C reaches every process of
// the group: the second and later signals must not end the run before it has written.
TEST(SignalTest, AnyNumberOfSignalsGiveThePartialOutputsOnce) {
  HSLAM_REQUIRE_DATA("radish/intel.clf.bz2", intel);
  TemporaryDirectory dir;
  const std::string out = dir.File("run");
  const pid_t pid = testing::StartHslam({"map", intel, "--method", "frontend", "--out", out},
                                        dir.File("stderr.txt"));
  ASSERT_TRUE(testing::WaitUntil(pid, [&] {
    return ReadTextFile(dir.File("stderr.txt")).find(" scans (") != std::string::npos;
  }));
  for (const int signal_number : {SIGTERM, SIGINT, SIGTERM, SIGTERM, SIGINT, SIGINT})
    kill(pid, signal_number);
  // 128 + the first signal handled: SIGTERM, or SIGINT when both were pending at once
  // (the kernel hands pending signals over lowest number first; seen on a loaded machine).
  const int code = testing::WaitForExit(pid);
  EXPECT_TRUE(code == 143 || code == 130) << code;
  const std::string err = ReadTextFile(dir.File("stderr.txt"));
  EXPECT_EQ(Count(err, "wrote partial outputs to " + out), 1) << err;
  EXPECT_NE(ReadTextFile(out + "/report.json").find("\"partial\": true"), std::string::npos);
  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(out + "/trajectory.tum", &trajectory).ok());
  EXPECT_GT(trajectory.size(), 0u);
  EXPECT_LT(trajectory.size(), 13631u);
}

TEST(SignalTest, AnInterruptBeforeTheFirstScanWritesNothing) {
  TemporaryDirectory dir;
  const std::string log = dir.File("corridor.clf");
  testing::WriteTextFile(log, testing::CorridorLog(40));
  for (const char* method : {"hybrid", "odometry"}) {
    const std::string out = dir.File(std::string("run-") + method);
    const pid_t pid = testing::StartHslam({"map", log, "--method", method, "--out", out},
                                          dir.File("stderr.txt"), testing::StartWithAPendingSigint);
    EXPECT_EQ(testing::WaitForExit(pid), 130) << method;
    EXPECT_EQ(
        ReadTextFile(dir.File("stderr.txt")),
        "hslam map: interrupted before any scan was placed; nothing written to " + out + "\n");
    EXPECT_FALSE(std::filesystem::exists(out)) << method;
  }
  // An earlier run's outputs stay as they were.
  const std::string out = dir.File("run");
  ASSERT_EQ(testing::RunHslam("map " + log + " --out " + out + " --quiet"), 0);
  const std::string earlier = ReadTextFile(out + "/report.json");
  const pid_t pid = testing::StartHslam({"map", log, "--method", "psm", "--out", out},
                                        dir.File("stderr.txt"), testing::StartWithAPendingSigint);
  EXPECT_EQ(testing::WaitForExit(pid), 130);
  EXPECT_EQ(ReadTextFile(out + "/report.json"), earlier);
}

}  // namespace
}  // namespace hslam::apps
