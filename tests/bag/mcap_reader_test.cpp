#include "bag/mcap_reader.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace hslam::bag {
namespace {

std::string Fixture(const std::string& name) {
  return std::string(HSLAM_BAG_FIXTURE_DIR) + "/" + name;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

struct Read {
  std::vector<std::string> topics;
  std::vector<std::string> data;
  std::vector<std::uint64_t> log_times_ns;
  int in_chunks = 0;
};

Read ReadAll(McapReader* reader) {
  Read read;
  McapMessage message;
  while (reader->Next(&message)) {
    read.topics.push_back(message.channel->topic);
    read.data.emplace_back(reinterpret_cast<const char*>(message.data), message.size);
    read.log_times_ns.push_back(message.log_time_ns);
    read.in_chunks += message.in_chunk;
  }
  return read;
}

TEST(McapReaderTest, ReadsEveryMessageOfChunkedFilesInFileOrder) {
  std::unique_ptr<McapReader> reader;
  ASSERT_TRUE(McapReader::Open(Fixture("basic.mcap"), &reader).ok());
  EXPECT_EQ(reader->profile(), "ros2");
  const Read read = ReadAll(reader.get());
  ASSERT_TRUE(reader->status().ok()) << reader->status().message();
  EXPECT_FALSE(reader->truncated()) << reader->warning();
  ASSERT_EQ(read.topics.size(), 41u);  // /tf_static, then 10 x (/odom, /scan, /imu, /imu)
  EXPECT_EQ(read.topics[0], "/tf_static");
  EXPECT_EQ(read.topics[1], "/odom");
  EXPECT_EQ(read.topics[2], "/scan");
  EXPECT_EQ(read.log_times_ns[2], 100005000000ull);
  EXPECT_EQ(read.in_chunks, 41);
  ASSERT_EQ(reader->channels().size(), 4u);
  EXPECT_EQ(reader->channels().begin()->second.schema_name, "tf2_msgs/msg/TFMessage");
}

TEST(McapReaderTest, Lz4AndZstdChunksHoldTheSameMessages) {
  std::unique_ptr<McapReader> plain, lz4, zstd;
  ASSERT_TRUE(McapReader::Open(Fixture("basic.mcap"), &plain).ok());
  ASSERT_TRUE(McapReader::Open(Fixture("basic_lz4.mcap"), &lz4).ok());
  ASSERT_TRUE(McapReader::Open(Fixture("basic_zstd.mcap"), &zstd).ok());
  const Read a = ReadAll(plain.get()), b = ReadAll(lz4.get()), c = ReadAll(zstd.get());
  ASSERT_TRUE(lz4->status().ok()) << lz4->status().message();
  ASSERT_TRUE(zstd->status().ok()) << zstd->status().message();
  EXPECT_EQ(a.data, b.data);
  EXPECT_EQ(a.data, c.data);
  EXPECT_EQ(a.topics, c.topics);
}

TEST(McapReaderTest, AFileCutShortReadsItsWholeRecordsWithAWarning) {
  std::unique_ptr<McapReader> reader;
  ASSERT_TRUE(McapReader::Open(Fixture("truncated.mcap"), &reader).ok());
  const Read read = ReadAll(reader.get());
  EXPECT_TRUE(reader->status().ok()) << reader->status().message();
  EXPECT_TRUE(reader->truncated());
  EXPECT_EQ(read.topics.size(), 6u);  // /tf_static and 5 scans
  EXPECT_EQ(read.in_chunks, 0);
  EXPECT_EQ(reader->warning().rfind(Fixture("truncated.mcap") + ": truncated at byte ", 0), 0u)
      << reader->warning();
}

TEST(McapReaderTest, AnUnknownCompressionIsAnErrorNamingTheChunksOffset) {
  std::unique_ptr<McapReader> reader;
  ASSERT_TRUE(McapReader::Open(Fixture("unknown_compression.mcap"), &reader).ok());
  ReadAll(reader.get());
  ASSERT_FALSE(reader->status().ok());
  EXPECT_EQ(reader->status().message(),
            Fixture("unknown_compression.mcap") +
                ": byte 47: chunk compression 'brotli' is not supported (supported: none, lz4, "
                "zstd)");
}

// Found by mcap_reader_fuzzer: a string of the file quoted in an error stays one line.
TEST(McapReaderTest, ControlCharactersOfTheFileAreEscapedInErrors) {
  std::string bytes = ReadBytes(Fixture("unknown_compression.mcap"));
  std::size_t at;
  while ((at = bytes.find("brotli")) != std::string::npos) bytes.replace(at, 6, "br\nt\ri");
  std::unique_ptr<McapReader> reader;
  ASSERT_TRUE(McapReader::FromMemory("x.mcap", bytes, &reader).ok());
  ReadAll(reader.get());
  EXPECT_EQ(reader->status().message(),
            "x.mcap: byte 47: chunk compression 'br\\x0at\\x0di' is not supported (supported: "
            "none, lz4, zstd)");
}

TEST(McapReaderTest, NotMcapOrABrokenHeaderIsAnError) {
  std::unique_ptr<McapReader> reader;
  Status status = McapReader::FromMemory("x.mcap", "#ROSBAG V2.0\n", &reader);
  EXPECT_EQ(status.message(), "x.mcap: byte 0: not an MCAP file (no MCAP magic)");
  const std::string magic("\x89MCAP0\r\n", 8);
  status = McapReader::FromMemory("x.mcap", magic, &reader);
  EXPECT_NE(status.message().find("byte 8: no MCAP Header record"), std::string::npos);
  // A Header record claiming more bytes than the file has.
  std::string huge = magic + std::string("\x01\xff\xff\xff\xff\xff\xff\xff\x7f", 9);
  status = McapReader::FromMemory("x.mcap", huge, &reader);
  EXPECT_NE(status.message().find("Header record of"), std::string::npos) << status.message();
  status = McapReader::Open("/nonexistent/x.mcap", &reader);
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
}

// Every prefix of a valid file either reads to a (possibly truncated) end or fails with a
// one-line error naming the file: never a crash (ASan in stage 2 of scripts/test.sh).
TEST(McapReaderTest, EveryPrefixOfAFileReadsOrFailsCleanly) {
  const std::string bytes = ReadBytes(Fixture("basic_zstd.mcap"));
  for (std::size_t size = 0; size <= bytes.size(); size += 97) {
    std::unique_ptr<McapReader> reader;
    const std::string_view prefix(bytes.data(), size);
    if (!McapReader::FromMemory("p.mcap", prefix, &reader).ok()) continue;
    ReadAll(reader.get());
    if (!reader->status().ok()) {
      EXPECT_EQ(reader->status().message().rfind("p.mcap: byte ", 0), 0u);
    } else {
      EXPECT_TRUE(reader->truncated());
    }
  }
}

}  // namespace
}  // namespace hslam::bag
