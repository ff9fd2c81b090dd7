#include "bag/log_format.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/testing/test_support.h"

namespace hslam::bag {
namespace {

using testing::TemporaryDirectory;
using testing::WriteTextFile;

LogFormat Detect(const std::string& path) {
  LogFormat format = LogFormat::kCarmen;
  const Status status = DetectLogFormat(path, &format);
  EXPECT_TRUE(status.ok()) << status.message();
  return format;
}

TEST(LogFormatTest, TellsFormatsByTheirFirstBytesNotTheirNames) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("a.clf"), std::string("\x89MCAP0\r\n", 8) + "rest");
  WriteTextFile(dir.File("b.mcap"), "#ROSBAG V2.0\nrest");
  WriteTextFile(dir.File("c.bag"), "# a CARMEN log\nODOM 0 0 0 0 0 0 1 h 1\n");
  WriteTextFile(dir.File("d"), "\x1f\x8b\x08\x00rest");
  WriteTextFile(dir.File("e"), "BZh91AY&SY");
  EXPECT_EQ(Detect(dir.File("a.clf")), LogFormat::kMcap);
  EXPECT_EQ(Detect(dir.File("b.mcap")), LogFormat::kRos1Bag);
  EXPECT_EQ(Detect(dir.File("c.bag")), LogFormat::kCarmen);
  EXPECT_EQ(Detect(dir.File("d")), LogFormat::kCarmen);
  EXPECT_EQ(Detect(dir.File("e")), LogFormat::kCarmen);
  EXPECT_EQ(Detect(std::string(HSLAM_BAG_FIXTURE_DIR) + "/basic_zstd.mcap"), LogFormat::kMcap);
}

TEST(LogFormatTest, AFolderWithMetadataYamlIsARosbag2Bag) {
  TemporaryDirectory dir;
  std::filesystem::create_directories(dir.File("bag"));
  WriteTextFile(dir.File("bag/metadata.yaml"), "rosbag2_bagfile_information:\n");
  EXPECT_EQ(Detect(dir.File("bag")), LogFormat::kRosbag2);
  EXPECT_STREQ(LogFormatName(LogFormat::kRosbag2), "rosbag2 folder");
}

// Nothing to read: left to the CARMEN reader, whose errors say which problem it is.
TEST(LogFormatTest, MissingEmptyAndFoldersAreLeftToTheTextReader) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("empty"), "");
  EXPECT_EQ(Detect(dir.File("missing")), LogFormat::kCarmen);
  EXPECT_EQ(Detect(dir.File("empty")), LogFormat::kCarmen);
  EXPECT_EQ(Detect(dir.path()), LogFormat::kCarmen);
}

TEST(LogFormatTest, UnknownBinaryDataIsAnErrorNamingTheFile) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("x.bin"), std::string("\x00\x01\x02\x03PK\x03\x04", 8));
  LogFormat format;
  const Status status = DetectLogFormat(dir.File("x.bin"), &format);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_EQ(status.message().rfind(dir.File("x.bin") + ": byte 0: unknown log format", 0), 0u)
      << status.message();
}

}  // namespace
}  // namespace hslam::bag
