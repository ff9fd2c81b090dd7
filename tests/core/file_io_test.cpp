#include "core/file_io.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <string>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::ReadTextFile;
using testing::TemporaryDirectory;
using testing::WriteTextFile;

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The temporary name the writer used to derive from its pid: a symlink planted there must
// not be written through.
TEST(FileIoTest, NeverWritesThroughASymlinkAtThePredictableTemporaryName) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("victim.txt"), "precious\n");
  const std::string target = dir.File("out/trajectory.tum");
  std::filesystem::create_directory(dir.File("out"));
  std::filesystem::create_symlink(dir.File("victim.txt"),
                                  target + ".tmp." + std::to_string(::getpid()));
  ASSERT_TRUE(WriteFileAtomically(target, "new content\n").ok());
  EXPECT_EQ(ReadTextFile(dir.File("victim.txt")), "precious\n");
  EXPECT_EQ(ReadTextFile(target), "new content\n");
  EXPECT_FALSE(std::filesystem::is_symlink(target));
}

TEST(FileIoTest, WritesTheUsualModeAndLeavesNoTemporaryFile) {
  TemporaryDirectory dir;
  ASSERT_TRUE(WriteFileAtomically(dir.File("a.txt"), "one").ok());
  ASSERT_TRUE(WriteFileAtomically(dir.File("a.txt"), "two").ok());
  EXPECT_EQ(ReadTextFile(dir.File("a.txt")), "two");
  struct stat info = {};
  ASSERT_EQ(::stat(dir.File("a.txt").c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0666 & ~ProcessUmask());
  EXPECT_EQ(Entries(dir.path()), std::vector<std::string>({"a.txt"}));
}

// A write the system refuses (here a file size limit, EFBIG; a full disk, ENOSPC, takes
// the same path) is an I/O error with the errno text; the earlier file stays.
TEST(FileIoTest, AFailedWriteIsAnIoErrorAndKeepsTheEarlierFile) {
  TemporaryDirectory dir;
  ASSERT_TRUE(WriteFileAtomically(dir.File("a.txt"), "earlier").ok());
  struct rlimit previous = {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &previous), 0);
  const auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit limit = previous;
  limit.rlim_cur = 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  const Status status = WriteFileAtomically(dir.File("a.txt"), std::string(4096, 'x'));
  ::setrlimit(RLIMIT_FSIZE, &previous);
  std::signal(SIGXFSZ, previous_handler);
  EXPECT_EQ(status.code(), Status::Code::kIoError);
  EXPECT_NE(status.message().find("a.txt: write failed: File too large"), std::string::npos)
      << status.message();
  EXPECT_EQ(ReadTextFile(dir.File("a.txt")), "earlier");
  EXPECT_EQ(Entries(dir.path()), std::vector<std::string>({"a.txt"}));
}

}  // namespace
}  // namespace hslam
