// hslam compare's runs (apps/compare_runs, through the hslam binary): a failing compare
// leaves an earlier comparison whole; a signal reaches the runs, which end before compare
// does, and the table of what they wrote is marked partial.
#include "apps/compare_runs.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/trajectory_io.h"
#include "tests/testing/test_support.h"

namespace hslam::apps::compare {
namespace {

namespace fs = std::filesystem;
using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;
using testing::WriteTextFile;

std::vector<std::pair<std::string, std::string>> Snapshot(const std::string& dir) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file())
      files.emplace_back(entry.path().string(), ReadTextFile(entry.path().string()));
  std::sort(files.begin(), files.end());
  return files;
}

// A log and its ground truth: the corridor of the test support, 60 scans.
class CompareRunsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    log_ = dir_.File("corridor.clf");
    WriteTextFile(log_, testing::CorridorLog(60));
    Trajectory truth;
    for (int i = 0; i < 60; ++i) truth.push_back({10.0 + 0.1 * i, Pose2(1.0 + 0.05 * i, 2, 0)});
    ASSERT_TRUE(WriteTumTrajectory(dir_.File("truth.tum"), truth).ok());
  }
  std::string Compare(const std::string& log, const std::string& out) const {
    return "compare " + log + " --groundtruth " + dir_.File("truth.tum") +
           " --methods odometry,psm --out " + out + " --quiet";
  }
  TemporaryDirectory dir_;
  std::string log_;
};

TEST_F(CompareRunsTest, AFailingCompareLeavesTheEarlierComparisonWhole) {
  const std::string out = dir_.File("cmp");
  ASSERT_EQ(RunHslam(Compare(log_, out)), 0);
  ASSERT_TRUE(fs::exists(out + "/runs/psm/trajectory.tum"));
  const auto earlier = Snapshot(out);
  WriteTextFile(dir_.File("garbage.clf"), "garbage line\n");
  std::string err;
  EXPECT_EQ(RunHslam(Compare(dir_.File("garbage.clf"), out), nullptr, &err), 1);
  EXPECT_NE(err.find("run psm failed: exit 2"), std::string::npos) << err;
  EXPECT_NE(err.find("nothing written to " + out), std::string::npos) << err;
  EXPECT_EQ(Snapshot(out), earlier);
  // Nothing left beside it either.
  std::vector<std::string> entries;
  for (const auto& entry : fs::directory_iterator(dir_.path()))
    entries.push_back(entry.path().filename().string());
  std::sort(entries.begin(), entries.end());
  EXPECT_EQ(entries, std::vector<std::string>({"cmp", "corridor.clf", "garbage.clf", "truth.tum"}));
}

TEST_F(CompareRunsTest, TableJsonNamesTheRunFoldersWhereTheyEndUp) {
  const std::string out = dir_.File("cmp");
  ASSERT_EQ(RunHslam(Compare(log_, out)), 0);
  const std::string table = ReadTextFile(out + "/table.json");
  EXPECT_NE(table.find("\"run_dir\": \"" + out + "/runs/psm\""), std::string::npos) << table;
  EXPECT_NE(table.find("\"partial\": false"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/runs/psm/stderr.txt"));
}

TEST_F(CompareRunsTest, AnInterruptBeforeAnyRunWritesNothing) {
  const std::string out = dir_.File("cmp");
  const pid_t pid = testing::StartHslam({"compare", log_, "--groundtruth", dir_.File("truth.tum"),
                                         "--methods", "odometry,psm", "--out", out},
                                        dir_.File("stderr.txt"), testing::StartWithAPendingSigint);
  EXPECT_EQ(testing::WaitForExit(pid), 130);
  EXPECT_NE(ReadTextFile(dir_.File("stderr.txt")).find("nothing written to " + out),
            std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}

// The staging folder of the compare writing `out` (empty while there is none).
std::string StagingOf(const std::string& out) {
  const fs::path path(out);
  for (const auto& entry : fs::directory_iterator(path.parent_path()))
    if (entry.path().filename().string().rfind("." + path.filename().string() + ".hslam-stage-",
                                               0) == 0)
      return entry.path().string();
  return "";
}

TEST(CompareSignalTest, ASigintReachesTheRunsAndGivesAPartialTable) {
  HSLAM_REQUIRE_DATA("radish/intel.clf.bz2", intel);
  HSLAM_REQUIRE_DATA("radish/intel.relations", relations);
  TemporaryDirectory dir;
  const std::string out = dir.File("cmp");
  const pid_t pid = testing::StartHslam({"compare", intel, "--relations", relations, "--methods",
                                         "odometry,hybrid", "--jobs", "2", "--out", out, "--quiet"},
                                        dir.File("stderr.txt"));
  // The signal comes once odometry has finished and while hybrid runs.
  ASSERT_TRUE(testing::WaitUntil(pid, [&] {
    const std::string staging = StagingOf(out);
    return !staging.empty() && fs::exists(staging + "/runs/odometry/report.json");
  }));
  const std::vector<pid_t> children = testing::ChildrenOf(pid);
  ASSERT_FALSE(children.empty());
  kill(pid, SIGINT);
  EXPECT_EQ(testing::WaitForExit(pid), 130);
  // compare waited for its runs: none is left running, writing into DIR/runs/.
  for (const pid_t child : children) EXPECT_NE(kill(child, 0), 0) << "run " << child << " alive";
  const std::string markdown = ReadTextFile(out + "/table.md");
  EXPECT_NE(markdown.find("**Partial**: compare was interrupted"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| odometry |"), std::string::npos) << markdown;
  const std::string table = ReadTextFile(out + "/table.json");
  EXPECT_EQ(table.find("\"partial\": true"), table.find("\"partial\"")) << table;
  EXPECT_TRUE(fs::exists(out + "/runs/odometry/trajectory.tum"));
  EXPECT_TRUE(StagingOf(out).empty());
}

}  // namespace
}  // namespace hslam::apps::compare
