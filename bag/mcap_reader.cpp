// MCAP reader after the MCAP format specification (https://mcap.dev/spec, version 0):
//   Magic (8 bytes: 0x89 "MCAP0" CR LF), records, Footer, Magic.
//   Record = opcode (uint8), body length (uint64), body; integers little endian; strings
//   and byte arrays prefixed by a uint32 length (the Chunk's records by a uint64 one).
#include "bag/mcap_reader.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/text_parsing.h"

namespace hslam::bag {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::size_t kRecordHeaderBytes = 9;
constexpr std::size_t kFooterBytes = 20;

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
};

// Little-endian fields of one record body; a read past its end clears ok.
class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::uint64_t size) : data_(data), left_(size) {}
  bool ok() const { return ok_; }
  const std::uint8_t* position() const { return data_; }
  std::uint64_t left() const { return left_; }

  template <typename T>
  T Uint() {
    if (!Need(sizeof(T))) return 0;
    T value = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) value |= T(data_[i]) << (8 * i);
    Advance(sizeof(T));
    return value;
  }
  std::string String() {
    const std::uint32_t length = Uint<std::uint32_t>();
    if (!Need(length)) return {};
    std::string value(reinterpret_cast<const char*>(data_), length);
    Advance(length);
    return value;
  }
  void Skip(std::uint64_t bytes) {
    if (Need(bytes)) Advance(bytes);
  }

 private:
  bool Need(std::uint64_t bytes) {
    ok_ = ok_ && bytes <= left_;
    return ok_;
  }
  void Advance(std::uint64_t bytes) {
    data_ += bytes;
    left_ -= bytes;
  }
  const std::uint8_t* data_;
  std::uint64_t left_;
  bool ok_ = true;
};

std::uint64_t LittleEndian64(const std::uint8_t* bytes) {
  std::uint64_t value = 0;
  for (int i = 0; i < 8; ++i) value |= std::uint64_t(bytes[i]) << (8 * i);
  return value;
}

}  // namespace

// Sequential bytes with a known total size.
class McapReader::Source {
 public:
  virtual ~Source() = default;
  std::uint64_t size() const { return size_; }
  std::uint64_t position() const { return position_; }
  std::uint64_t left() const { return size_ - position_; }
  // Reads up to `bytes`; returns how many were read (fewer at the end or on an error).
  virtual std::size_t Read(std::uint8_t* out, std::size_t bytes) = 0;
  virtual bool Skip(std::uint64_t bytes) = 0;
  // The system's reason for a failed read, empty if none.
  virtual std::string error() const { return {}; }

 protected:
  std::uint64_t size_ = 0;
  std::uint64_t position_ = 0;
};

namespace {

class FileSource : public McapReader::Source {
 public:
  static Status Open(const std::string& path, std::unique_ptr<McapReader::Source>* source) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (file == nullptr)
      return Status::InvalidInput(path + ": cannot open: " + std::strerror(errno));
    auto opened = std::unique_ptr<FileSource>(new FileSource(file));
    const off_t size = fseeko(file, 0, SEEK_END) == 0 ? ftello(file) : -1;
    if (size < 0 || fseeko(file, 0, SEEK_SET) != 0)
      return Status::InvalidInput(path + ": cannot read (not a regular file?)");
    opened->size_ = static_cast<std::uint64_t>(size);
    *source = std::move(opened);
    return Status::Ok();
  }
  ~FileSource() override { std::fclose(file_); }

  std::size_t Read(std::uint8_t* out, std::size_t bytes) override {
    const std::size_t read = bytes == 0 ? 0 : std::fread(out, 1, bytes, file_);
    if (read < bytes && std::ferror(file_)) error_ = std::strerror(errno);
    position_ += read;
    return read;
  }
  bool Skip(std::uint64_t bytes) override {
    if (bytes > left() || fseeko(file_, static_cast<off_t>(bytes), SEEK_CUR) != 0) return false;
    position_ += bytes;
    return true;
  }
  std::string error() const override { return error_; }

 private:
  explicit FileSource(std::FILE* file) : file_(file) {
    // Records are read whole: a larger stdio buffer halves the read calls on small ones.
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
  }
  std::FILE* file_;
  std::string error_;
};

class MemorySource : public McapReader::Source {
 public:
  explicit MemorySource(std::string_view bytes) : bytes_(bytes) { size_ = bytes.size(); }
  std::size_t Read(std::uint8_t* out, std::size_t bytes) override {
    const std::size_t read = static_cast<std::size_t>(std::min<std::uint64_t>(bytes, left()));
    if (read > 0) std::memcpy(out, bytes_.data() + position_, read);
    position_ += read;
    return read;
  }
  bool Skip(std::uint64_t bytes) override {
    if (bytes > left()) return false;
    position_ += bytes;
    return true;
  }

 private:
  std::string_view bytes_;
};

}  // namespace

McapReader::McapReader(std::string name, std::unique_ptr<Source> source)
    : name_(std::move(name)), source_(std::move(source)) {}
McapReader::~McapReader() = default;

Status McapReader::Open(const std::string& path, std::unique_ptr<McapReader>* reader) {
  std::unique_ptr<Source> source;
  if (Status s = FileSource::Open(path, &source); !s.ok()) return s;
  reader->reset(new McapReader(path, std::move(source)));
  return (*reader)->ReadStart();
}

Status McapReader::FromMemory(std::string name, std::string_view bytes,
                              std::unique_ptr<McapReader>* reader) {
  reader->reset(new McapReader(std::move(name), std::make_unique<MemorySource>(bytes)));
  return (*reader)->ReadStart();
}

bool McapReader::Fail(std::uint64_t offset, const std::string& what) {
  // `what` may quote the file's strings (a compression name, a topic): escaped, one line.
  status_ =
      Status::InvalidInput(name_ + ": byte " + std::to_string(offset) + ": " + PrintableText(what));
  done_ = true;
  return false;
}

void McapReader::EndTruncated(std::uint64_t offset, const std::string& what) {
  truncated_ = true;
  done_ = true;
  warning_ = name_ + ": truncated at byte " + std::to_string(offset) + " (" + what +
             "): read the whole records before it";
  if (const std::string error = source_->error(); !error.empty())
    status_ =
        Status::IoError(name_ + ": read failed at byte " + std::to_string(offset) + ": " + error);
}

std::string McapReader::Where(const McapMessage& message) const {
  if (!message.in_chunk)
    return name_ + ": message at byte " + std::to_string(message.record_offset);
  return name_ + ": message at offset " + std::to_string(message.record_offset) +
         " of the chunk at byte " + std::to_string(message.chunk_offset);
}

Status McapReader::ReadStart() {
  std::uint8_t magic[sizeof(kMagic)];
  if (source_->Read(magic, sizeof(magic)) != sizeof(magic) ||
      std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    return Status::InvalidInput(name_ + ": byte 0: not an MCAP file (no MCAP magic)");
  std::uint8_t header[kRecordHeaderBytes];
  if (source_->Read(header, sizeof(header)) != sizeof(header) || header[0] != kHeader)
    return Status::InvalidInput(name_ + ": byte 8: no MCAP Header record after the magic");
  const std::uint64_t length = LittleEndian64(header + 1);
  if (length > source_->left())
    return Status::InvalidInput(name_ + ": byte 8: Header record of " + std::to_string(length) +
                                " bytes, the file has " + std::to_string(source_->left()) +
                                " left");
  record_.resize(static_cast<std::size_t>(length));
  if (source_->Read(record_.data(), record_.size()) != record_.size())
    return Status::InvalidInput(name_ + ": byte 8: cannot read the Header record");
  Cursor cursor(record_.data(), record_.size());
  profile_ = cursor.String();
  cursor.String();  // library
  if (!cursor.ok()) return Status::InvalidInput(name_ + ": byte 8: malformed Header record");
  return Status::Ok();
}

bool McapReader::Next(McapMessage* message) {
  bool got = false;
  while (!done_ && !got) {
    if (in_chunk_) {
      if (chunk_position_ >= chunk_.size()) {
        in_chunk_ = false;
        continue;
      }
      const std::uint64_t offset = chunk_position_;
      const std::uint64_t left = chunk_.size() - chunk_position_;
      const std::string where = "offset " + std::to_string(offset) + " of its records";
      if (left < kRecordHeaderBytes)
        return Fail(chunk_record_offset_, "chunk record cut short at " + where);
      const std::uint8_t opcode = chunk_[chunk_position_];
      const std::uint64_t length = LittleEndian64(&chunk_[chunk_position_ + 1]);
      if (length > left - kRecordHeaderBytes)
        return Fail(chunk_record_offset_, "chunk record of " + std::to_string(length) +
                                              " bytes at " + where + " overruns the chunk");
      chunk_position_ += kRecordHeaderBytes + static_cast<std::size_t>(length);
      if (opcode == kChunk) return Fail(chunk_record_offset_, "a chunk inside a chunk at " + where);
      if (!HandleRecord(opcode, &chunk_[offset + kRecordHeaderBytes], length, offset, true, message,
                        &got))
        return false;
      continue;
    }
    const std::uint64_t offset = source_->position();
    std::uint8_t header[kRecordHeaderBytes];
    const std::size_t read = source_->Read(header, sizeof(header));
    if (read == 0) {
      EndTruncated(offset, "no Footer record");
      break;
    }
    if (read < sizeof(header)) {
      EndTruncated(offset, "a record header cut short");
      break;
    }
    const std::uint8_t opcode = header[0];
    const std::uint64_t length = LittleEndian64(header + 1);
    if (length > source_->left()) {
      EndTruncated(offset, "a record of " + std::to_string(length) + " bytes, " +
                               std::to_string(source_->left()) + " left");
      break;
    }
    const bool needed = opcode == kSchema || opcode == kChannel || opcode == kMessage ||
                        opcode == kChunk || opcode == kFooter;
    if (!needed) {
      if (!source_->Skip(length)) return Fail(offset, "cannot skip a record");
      continue;
    }
    record_.resize(static_cast<std::size_t>(length));
    if (source_->Read(record_.data(), record_.size()) != record_.size()) {
      EndTruncated(offset, "a record cut short");
      break;
    }
    if (opcode == kFooter) {
      std::uint8_t magic[sizeof(kMagic)];
      if (length != kFooterBytes) return Fail(offset, "Footer record is not 20 bytes");
      if (source_->Read(magic, sizeof(magic)) != sizeof(magic) ||
          std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) {
        EndTruncated(source_->position(), "no magic after the Footer");
        break;
      }
      done_ = true;
      break;
    }
    if (opcode == kChunk) {
      if (!LoadChunk(record_.data(), length, offset)) return false;
      continue;
    }
    if (!HandleRecord(opcode, record_.data(), length, offset, false, message, &got)) return false;
  }
  return got;
}

bool McapReader::LoadChunk(const std::uint8_t* body, std::uint64_t length, std::uint64_t offset) {
  Cursor cursor(body, length);
  cursor.Uint<std::uint64_t>();  // message_start_time
  cursor.Uint<std::uint64_t>();  // message_end_time
  const std::uint64_t uncompressed_size = cursor.Uint<std::uint64_t>();
  cursor.Uint<std::uint32_t>();  // uncompressed_crc (not checked)
  const std::string compression = cursor.String();
  const std::uint64_t records_length = cursor.Uint<std::uint64_t>();
  if (!cursor.ok() || records_length > cursor.left()) return Fail(offset, "malformed Chunk record");
  if (!ChunkDecompressor::IsSupported(compression))
    return Fail(offset, "chunk compression '" + compression +
                            "' is not supported (supported: none, lz4, zstd)");
  std::string why;
  if (!decompressor_.Decompress(compression, cursor.position(),
                                static_cast<std::size_t>(records_length), uncompressed_size,
                                &chunk_, &why))
    return Fail(offset, why);
  chunk_position_ = 0;
  chunk_record_offset_ = offset;
  in_chunk_ = true;
  return true;
}

bool McapReader::HandleRecord(std::uint8_t opcode, const std::uint8_t* body, std::uint64_t length,
                              std::uint64_t offset, bool in_chunk, McapMessage* message,
                              bool* got) {
  const std::uint64_t where = in_chunk ? chunk_record_offset_ : offset;
  const std::string inner =
      in_chunk ? " (at offset " + std::to_string(offset) + " of the chunk's records)" : "";
  Cursor cursor(body, length);
  if (opcode == kSchema) {
    McapSchema schema;
    schema.id = cursor.Uint<std::uint16_t>();
    schema.name = cursor.String();
    schema.encoding = cursor.String();
    const std::uint32_t data_length = cursor.Uint<std::uint32_t>();
    cursor.Skip(data_length);
    if (!cursor.ok() || schema.id == 0) return Fail(where, "malformed Schema record" + inner);
    schemas_[schema.id] = std::move(schema);
  } else if (opcode == kChannel) {
    McapChannel channel;
    channel.id = cursor.Uint<std::uint16_t>();
    channel.schema_id = cursor.Uint<std::uint16_t>();
    channel.topic = cursor.String();
    channel.message_encoding = cursor.String();
    cursor.Skip(cursor.Uint<std::uint32_t>());  // metadata map, by its byte length
    if (!cursor.ok()) return Fail(where, "malformed Channel record" + inner);
    if (channel.schema_id != 0) {
      const auto schema = schemas_.find(channel.schema_id);
      if (schema == schemas_.end())
        return Fail(where, "channel " + channel.topic + " names schema " +
                               std::to_string(channel.schema_id) +
                               ", which no Schema record before it defines" + inner);
      channel.schema_name = schema->second.name;
    }
    const std::uint16_t id = channel.id;
    channels_[id] = std::move(channel);
  } else if (opcode == kMessage) {
    const std::uint16_t channel_id = cursor.Uint<std::uint16_t>();
    message->sequence = cursor.Uint<std::uint32_t>();
    message->log_time_ns = cursor.Uint<std::uint64_t>();
    message->publish_time_ns = cursor.Uint<std::uint64_t>();
    if (!cursor.ok()) return Fail(where, "malformed Message record" + inner);
    const auto channel = channels_.find(channel_id);
    if (channel == channels_.end())
      return Fail(where, "message on channel " + std::to_string(channel_id) +
                             ", which no Channel record before it defines" + inner);
    message->channel = &channel->second;
    message->data = cursor.position();
    message->size = static_cast<std::size_t>(cursor.left());
    message->record_offset = offset;
    message->chunk_offset = in_chunk ? chunk_record_offset_ : 0;
    message->in_chunk = in_chunk;
    *got = true;
  }
  return true;
}

}  // namespace hslam::bag
