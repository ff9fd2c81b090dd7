#ifndef HSLAM_BAG_MCAP_READER_H_
#define HSLAM_BAG_MCAP_READER_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bag/chunk_decompressor.h"
#include "core/status.h"

namespace hslam::bag {

// An MCAP Schema record (https://mcap.dev/spec): for ROS 2, name "sensor_msgs/msg/LaserScan",
// encoding "ros2msg" or "ros2idl".
struct McapSchema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
};

// An MCAP Channel record: a topic, its message encoding ("cdr" for ROS 2) and its schema.
struct McapChannel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;
  std::string schema_name;  // the schema's name ("" without one)
};

// One Message record. `data` points into the reader's buffer: valid until the next Next().
struct McapMessage {
  const McapChannel* channel = nullptr;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::uint64_t record_offset = 0;  // the Message record's byte offset in the file, or ...
  std::uint64_t chunk_offset = 0;   // ... in the chunk's records; the Chunk's offset here
  bool in_chunk = false;
};

// Reads an MCAP file's records in order from the start, as a stream: memory is one
// record, or one chunk (compressed and decompressed) when messages are chunked, whatever
// the file's length. Schema and Channel records are kept as they pass; Message records
// are handed out one at a time; Chunks ("", "lz4", "zstd") are decompressed and their
// records read the same way; every other record (indexes, statistics, attachments,
// metadata, summary offsets, unknown opcodes) is skipped. The summary section is never
// needed, so a file cut short (a recorder killed) reads up to its last whole record, with
// a warning. Errors name the file and the byte offset of the bad record.
class McapReader {
 public:
  // Opens `path` and checks the magic bytes and the Header record.
  static Status Open(const std::string& path, std::unique_ptr<McapReader>* reader);
  // Reads `bytes` (which must outlive the reader) as if it were the file `name`.
  static Status FromMemory(std::string name, std::string_view bytes,
                           std::unique_ptr<McapReader>* reader);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  // The next message in file order. False at the end of the file or on an error:
  // status() then tells which (ok at a clean or truncated end).
  bool Next(McapMessage* message);
  const Status& status() const { return status_; }

  // Set once the end is reached: the file ended before its Footer record and trailing
  // magic. warning() says where ("FILE: truncated at byte N ...").
  bool truncated() const { return truncated_; }
  const std::string& warning() const { return warning_; }

  const std::string& name() const { return name_; }
  const std::string& profile() const { return profile_; }
  const std::map<std::uint16_t, McapChannel>& channels() const { return channels_; }
  // "FILE: message at byte N" (or "... at offset M of the chunk at byte N"), for errors.
  std::string Where(const McapMessage& message) const;

  class Source;  // where the bytes come from (a file or memory)

 private:
  McapReader(std::string name, std::unique_ptr<Source> source);
  Status ReadStart();
  // Reads the next top-level record; false at the end or on an error (status_ set).
  bool NextRecord();
  // Parses one record of the data section or of a chunk. Sets *message for a Message.
  bool HandleRecord(std::uint8_t opcode, const std::uint8_t* body, std::uint64_t length,
                    std::uint64_t offset, bool in_chunk, McapMessage* message, bool* got);
  bool LoadChunk(const std::uint8_t* body, std::uint64_t length, std::uint64_t offset);
  bool Fail(std::uint64_t offset, const std::string& what);
  void EndTruncated(std::uint64_t offset, const std::string& what);

  const std::string name_;
  std::unique_ptr<Source> source_;
  Status status_;
  bool done_ = false;
  bool truncated_ = false;
  std::string warning_;
  std::string profile_;
  std::map<std::uint16_t, McapSchema> schemas_;
  std::map<std::uint16_t, McapChannel> channels_;

  std::vector<std::uint8_t> record_;  // the current top-level record's body
  std::vector<std::uint8_t> chunk_;   // the current chunk's decompressed records
  std::size_t chunk_position_ = 0;    // next record in chunk_
  std::uint64_t chunk_record_offset_ = 0;
  bool in_chunk_ = false;
  ChunkDecompressor decompressor_;
};

}  // namespace hslam::bag

#endif  // HSLAM_BAG_MCAP_READER_H_
