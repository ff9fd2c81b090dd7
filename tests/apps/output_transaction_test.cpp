#include "apps/output_transaction.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "tests/testing/test_support.h"

namespace hslam::apps {
namespace {

namespace fs = std::filesystem;
using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;
using testing::WriteTextFile;

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Every file of a folder tree with its content, to show that nothing changed.
std::vector<std::pair<std::string, std::string>> Snapshot(const std::string& dir) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file())
      files.emplace_back(entry.path().string(), ReadTextFile(entry.path().string()));
  std::sort(files.begin(), files.end());
  return files;
}

TEST(OutputTransactionTest, CommitReplacesTheOutputsAsAWholeAndKeepsOtherFiles) {
  TemporaryDirectory parent;
  const std::string dir = parent.File("run");
  fs::create_directory(dir);
  WriteTextFile(dir + "/trajectory.tum", "earlier");
  WriteTextFile(dir + "/graph.g2o", "earlier graph");          // not written again
  WriteTextFile(dir + "/map.pgm.tmp.4242", "a killed run's");  // an output's temporary file
  WriteTextFile(dir + "/notes.txt", "mine");                   // not an output
  std::unique_ptr<OutputTransaction> transaction;
  ASSERT_TRUE(
      OutputTransaction::Begin(dir, {"trajectory.tum", "graph.g2o", "map.pgm"}, &transaction).ok());
  ASSERT_TRUE(WriteFileAtomically(transaction->staging_dir() + "/trajectory.tum", "new").ok());
  EXPECT_EQ(ReadTextFile(dir + "/trajectory.tum"), "earlier");  // nothing seen before Commit
  ASSERT_TRUE(transaction->Commit().ok());
  transaction.reset();
  EXPECT_EQ(Entries(dir), std::vector<std::string>({"notes.txt", "trajectory.tum"}));
  EXPECT_EQ(ReadTextFile(dir + "/trajectory.tum"), "new");
  EXPECT_EQ(ReadTextFile(dir + "/notes.txt"), "mine");
  // No staging folder, old outputs or lock file beside DIR.
  EXPECT_EQ(Entries(parent.path()), std::vector<std::string>({"run"}));
}

TEST(OutputTransactionTest, WithoutCommitTheFolderStaysAsItWas) {
  TemporaryDirectory parent;
  const std::string dir = parent.File("run");
  fs::create_directory(dir);
  WriteTextFile(dir + "/trajectory.tum", "earlier");
  {
    std::unique_ptr<OutputTransaction> transaction;
    ASSERT_TRUE(OutputTransaction::Begin(dir, {"trajectory.tum"}, &transaction).ok());
    ASSERT_TRUE(WriteFileAtomically(transaction->staging_dir() + "/trajectory.tum", "new").ok());
  }
  EXPECT_EQ(ReadTextFile(dir + "/trajectory.tum"), "earlier");
  EXPECT_EQ(Entries(parent.path()), std::vector<std::string>({"run"}));
  // A new folder is not even created.
  {
    std::unique_ptr<OutputTransaction> transaction;
    ASSERT_TRUE(OutputTransaction::Begin(parent.File("new"), {"a"}, &transaction).ok());
  }
  EXPECT_FALSE(fs::exists(parent.File("new")));
}

TEST(OutputTransactionTest, ASecondRunIntoTheSameFolderIsRefusedNamingTheFirst) {
  TemporaryDirectory parent;
  std::unique_ptr<OutputTransaction> first, second;
  ASSERT_TRUE(OutputTransaction::Begin(parent.File("run"), {"a"}, &first).ok());
  const Status refused = OutputTransaction::Begin(parent.File("run") + "/", {"a"}, &second);
  EXPECT_EQ(refused.code(), Status::Code::kInvalidInput);
  EXPECT_EQ(refused.message(),
            parent.File("run") + "/ is in use by hslam (pid " + std::to_string(::getpid()) + ")");
  first.reset();
  EXPECT_TRUE(OutputTransaction::Begin(parent.File("run"), {"a"}, &second).ok());
}

TEST(OutputTransactionTest, StagingFoldersOfKilledRunsAreRemoved) {
  TemporaryDirectory parent;
  for (const char* name : {".run.hslam-stage-a1B2c3", ".run.hslam-old-xYz789",
                           ".run.hslam-stage-x.hslam-stage-abcdef", ".other.hslam-stage-a1B2c3"}) {
    fs::create_directory(parent.File(name));
    WriteTextFile(parent.File(name) + "/map.pgm.tmp.77", "half");
  }
  std::unique_ptr<OutputTransaction> transaction;
  ASSERT_TRUE(OutputTransaction::Begin(parent.File("run"), {"a"}, &transaction).ok());
  transaction.reset();
  // Only DIR "run"'s own leftovers go.
  EXPECT_EQ(Entries(parent.path()),
            std::vector<std::string>(
                {".other.hslam-stage-a1B2c3", ".run.hslam-stage-x.hslam-stage-abcdef"}));
}

TEST(OutputTransactionTest, RefusesFoldersItCannotUse) {
  TemporaryDirectory parent;
  std::unique_ptr<OutputTransaction> transaction;
  WriteTextFile(parent.File("file"), "x");
  for (const auto& [dir, reason] : std::vector<std::pair<std::string, std::string>>{
           {"", "'' is not a folder name"},
           {parent.File("file"), "exists and is not a directory"},
           {parent.File("file/run"), "cannot create folder"},
           {".", "holds the current directory"},
           {"/proc/hslam-no-such-folder/run", "cannot create folder"}}) {
    const Status status = OutputTransaction::Begin(dir, {"a"}, &transaction);
    EXPECT_EQ(status.code(), Status::Code::kInvalidInput) << dir;
    EXPECT_NE(status.message().find(reason), std::string::npos) << status.message();
    EXPECT_EQ(transaction, nullptr);
  }
}

// The commands (hslam binary) through their output folders.
class OutputCommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    log_ = dir_.File("corridor.clf");
    WriteTextFile(log_, testing::CorridorLog(60));
  }
  TemporaryDirectory dir_;
  std::string log_;
};

// Item 1 and 6 of issue 23: a write the system refuses midway (a file size limit here;
// a full disk takes the same path) leaves the earlier run's complete set, and is exit 1
// with the errno text.
void LimitFileSizeTo16KiB() {
  std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit limit = {16 * 1024, 16 * 1024};
  setrlimit(RLIMIT_FSIZE, &limit);
}

TEST_F(OutputCommandsTest, AFailedWriteKeepsTheEarlierRunWholeAndIsExit1) {
  const std::string out = dir_.File("run");
  ASSERT_EQ(RunHslam("map " + log_ + " --out " + out + " --quiet"), 0);
  const auto earlier = Snapshot(out);
  ASSERT_TRUE(fs::file_size(out + "/map.pgm") > 16 * 1024);         // this write fails
  ASSERT_TRUE(fs::file_size(out + "/trajectory.tum") < 16 * 1024);  // this one does not
  const pid_t pid = testing::StartHslam({"map", log_, "--out", out, "--method", "psm", "--quiet"},
                                        dir_.File("stderr.txt"), LimitFileSizeTo16KiB);
  EXPECT_EQ(testing::WaitForExit(pid), 1);
  const std::string err = ReadTextFile(dir_.File("stderr.txt"));
  EXPECT_EQ(err, out + "/map.pgm: write failed: File too large\n");
  EXPECT_EQ(Snapshot(out), earlier);
  EXPECT_EQ(Entries(dir_.path()), std::vector<std::string>({"corridor.clf", "run", "stderr.txt"}));
}

TEST_F(OutputCommandsTest, StagingFoldersOfKilledRunsAreRemovedByTheNextRun) {
  fs::create_directory(dir_.File(".run.hslam-stage-Q1w2E3"));
  WriteTextFile(dir_.File(".run.hslam-stage-Q1w2E3/map.pgm.tmp.123"), "half");
  ASSERT_EQ(RunHslam("map " + log_ + " --out " + dir_.File("run") + " --quiet"), 0);
  EXPECT_EQ(Entries(dir_.path()), std::vector<std::string>({"corridor.clf", "run"}));
}

// Item 6: the odometry method writes no graph; an earlier hybrid run's must not stay.
TEST_F(OutputCommandsTest, AnOdometryRunLeavesNoGraphOfAnEarlierHybridRun) {
  const std::string out = dir_.File("run");
  ASSERT_EQ(RunHslam("map " + log_ + " --out " + out + " --quiet"), 0);
  ASSERT_TRUE(fs::exists(out + "/graph.g2o"));
  WriteTextFile(out + "/notes.txt", "mine");
  ASSERT_EQ(RunHslam("map " + log_ + " --out " + out + " --method odometry --quiet"), 0);
  EXPECT_EQ(Entries(out),
            std::vector<std::string>({"map.pgm", "map.png", "map.yaml", "notes.txt", "report.html",
                                      "report.json", "trajectory.tum"}));
}

// Item 6: refine reads RUN_DIR; writing over it would lose the run it refines.
TEST_F(OutputCommandsTest, RefineRefusesToWriteOverItsOwnInput) {
  const std::string out = dir_.File("run");
  ASSERT_EQ(RunHslam("map " + log_ + " --out " + out + " --quiet"), 0);
  const auto earlier = Snapshot(out);
  std::string err;
  EXPECT_EQ(RunHslam("refine " + out + " --log " + log_ + " --out " + out + "/", nullptr, &err), 2);
  EXPECT_NE(err.find("is RUN_DIR"), std::string::npos) << err;
  EXPECT_EQ(Snapshot(out), earlier);
}

// Item 5: --out is checked before the log is read (here a log that fails only once read).
TEST_F(OutputCommandsTest, AnUnusableOutputFolderIsRefusedBeforeTheLogIsRead) {
  WriteTextFile(dir_.File("empty.clf"), "");
  WriteTextFile(dir_.File("file"), "");
  for (const std::string& out :
       {std::string("/proc/hslam-no-such-folder/run"), dir_.File("file")}) {
    std::string err;
    EXPECT_EQ(RunHslam("map " + dir_.File("empty.clf") + " --out " + out, nullptr, &err), 2) << out;
    EXPECT_EQ(err.rfind(out + ": ", 0), 0u) << err;
  }
}

// Item 3: a second run into a folder that a run is writing is refused, naming that run.
TEST_F(OutputCommandsTest, ASecondRunIntoTheSameFolderExits2NamingTheFirst) {
  HSLAM_REQUIRE_DATA("radish/intel.clf.bz2", intel);
  const std::string out = dir_.File("run");
  const pid_t first = testing::StartHslam({"map", intel, "--out", out, "--method", "frontend"},
                                          dir_.File("first.txt"));
  // Once it processes scans it has held the lock for a while.
  ASSERT_TRUE(testing::WaitUntil(first, [&] {
    return ReadTextFile(dir_.File("first.txt")).find(" scans (") != std::string::npos;
  }));
  std::string err;
  EXPECT_EQ(RunHslam("map " + log_ + " --out " + out, nullptr, &err), 2);
  EXPECT_EQ(err, out + " is in use by hslam (pid " + std::to_string(first) + ")\n");
  kill(first, SIGINT);
  EXPECT_EQ(testing::WaitForExit(first), 130);
  EXPECT_NE(ReadTextFile(out + "/report.json").find("\"method\": \"frontend\""), std::string::npos);
}

}  // namespace
}  // namespace hslam::apps
