#include "core/line_reader.h"

#include <bzlib.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>

#include "core/file_io.h"

namespace hslam {

// A byte source: Read returns the count read, 0 at the end, -1 on error (with `error`).
class LineReader::Source {
 public:
  virtual ~Source() = default;
  virtual long Read(char* data, size_t size, std::string* error) = 0;
  virtual const char* name() const = 0;
};

namespace {

constexpr size_t kChunkSize = 1 << 16;
// The longest line accepted. A whole line is buffered, so without a bound a few KB of
// bzip2 (or a binary file without newlines) could make it claim gigabytes; the longest
// real CARMEN line (100 000 beams and remissions) is a few MB.
constexpr size_t kMaxLineBytes = size_t{32} << 20;

class PlainSource : public LineReader::Source {
 public:
  explicit PlainSource(std::FILE* file) : file_(file) {}
  ~PlainSource() override { std::fclose(file_); }
  long Read(char* data, size_t size, std::string* error) override {
    const size_t n = std::fread(data, 1, size, file_);
    if (n == 0 && std::ferror(file_)) {
      *error = std::strerror(errno);
      return -1;
    }
    return static_cast<long>(n);
  }
  const char* name() const override { return "plain"; }

 private:
  std::FILE* file_;
};

class GzipSource : public LineReader::Source {
 public:
  explicit GzipSource(gzFile file) : file_(file) {}
  ~GzipSource() override { gzclose(file_); }
  long Read(char* data, size_t size, std::string* error) override {
    const int n = gzread(file_, data, static_cast<unsigned>(size));
    if (n < 0) {
      int code = 0;
      *error = std::string("corrupt gzip data (") + gzerror(file_, &code) + ")";
      return -1;
    }
    // gzread returns 0 both at the end and on a truncated stream; tell them apart.
    if (n == 0) {
      int code = 0;
      const char* message = gzerror(file_, &code);
      if (code != Z_OK && code != Z_STREAM_END) {
        *error = std::string("corrupt gzip data (") + message + ")";
        return -1;
      }
    }
    return n;
  }
  const char* name() const override { return "gzip"; }

 private:
  gzFile file_;
};

// bzip2 files may hold several concatenated streams (pbzip2 writes them): at each stream
// end the unused input is carried into a new decoder.
class Bzip2Source : public LineReader::Source {
 public:
  explicit Bzip2Source(std::FILE* file) : file_(file) { Open(nullptr, 0); }
  ~Bzip2Source() override {
    int error = 0;
    if (bz_ != nullptr) BZ2_bzReadClose(&error, bz_);
    std::fclose(file_);
  }
  long Read(char* data, size_t size, std::string* error) override {
    while (true) {
      if (bz_ == nullptr) return 0;
      int code = BZ_OK;
      const int n = BZ2_bzRead(&code, bz_, data, static_cast<int>(size));
      if (code == BZ_OK) return n;
      if (code == BZ_STREAM_END) {
        void* unused = nullptr;
        int unused_size = 0;
        BZ2_bzReadGetUnused(&code, bz_, &unused, &unused_size);
        std::string carry(static_cast<char*>(unused), static_cast<size_t>(unused_size));
        BZ2_bzReadClose(&code, bz_);
        bz_ = nullptr;
        if (carry.empty()) {
          const int next = std::fgetc(file_);
          if (next == EOF) {
            if (n > 0) return n;
            return 0;
          }
          carry.push_back(static_cast<char>(next));
        }
        Open(carry.data(), static_cast<int>(carry.size()));
        if (bz_ == nullptr) {
          *error = "corrupt bzip2 data (cannot start the next stream)";
          return -1;
        }
        if (n > 0) return n;
        continue;
      }
      *error = code == BZ_UNEXPECTED_EOF     ? "truncated bzip2 data"
               : code == BZ_DATA_ERROR_MAGIC ? "not bzip2 data"
               : code == BZ_DATA_ERROR       ? "corrupt bzip2 data (checksum or format error)"
                                             : "bzip2 read error";
      return -1;
    }
  }
  const char* name() const override { return "bzip2"; }

 private:
  void Open(char* unused, int unused_size) {
    int code = BZ_OK;
    bz_ = BZ2_bzReadOpen(&code, file_, 0, 0, unused, unused_size);
    if (code != BZ_OK) {
      if (bz_ != nullptr) BZ2_bzReadClose(&code, bz_);
      bz_ = nullptr;
    }
  }

  std::FILE* file_;
  BZFILE* bz_ = nullptr;
};

}  // namespace

LineReader::LineReader(std::string path, std::unique_ptr<Source> source)
    : path_(std::move(path)), source_(std::move(source)), buffer_(kChunkSize, '\0') {}

LineReader::~LineReader() = default;

Status LineReader::Open(const std::string& path, std::unique_ptr<LineReader>* reader) {
  const Status readable = CheckReadableFile(path);
  if (!readable.ok()) return readable;
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return Status::InvalidInput(path + ": cannot open: " + std::strerror(errno));
  unsigned char magic[3] = {0, 0, 0};
  const size_t n = std::fread(magic, 1, 3, file);
  std::rewind(file);
  std::unique_ptr<Source> source;
  if (n >= 2 && magic[0] == 0x1f && magic[1] == 0x8b) {
    std::fclose(file);
    gzFile gz = gzopen(path.c_str(), "rb");
    if (gz == nullptr) return Status::InvalidInput(path + ": cannot open gzip stream");
    gzbuffer(gz, 1 << 17);
    source = std::make_unique<GzipSource>(gz);
  } else if (n == 3 && magic[0] == 'B' && magic[1] == 'Z' && magic[2] == 'h') {
    source = std::make_unique<Bzip2Source>(file);
  } else {
    source = std::make_unique<PlainSource>(file);
  }
  reader->reset(new LineReader(path, std::move(source)));
  return Status::Ok();
}

const char* LineReader::compression() const { return source_->name(); }

bool LineReader::Refill() {
  if (eof_) return false;
  // Move the unread tail to the front, grow if one line fills the whole buffer.
  if (begin_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == buffer_.size()) {
    if (buffer_.size() >= kMaxLineBytes) {
      status_ = Status::InvalidInput(path_ + ":" + std::to_string(line_number_ + 1) +
                                     ": line longer than " + std::to_string(kMaxLineBytes >> 20) +
                                     " MiB (not a text file?)");
      eof_ = true;
      return false;
    }
    buffer_.resize(buffer_.size() * 2);
  }
  std::string error;
  const long n = source_->Read(buffer_.data() + end_, buffer_.size() - end_, &error);
  if (n < 0) {
    status_ = Status::InvalidInput(path_ + ":" + std::to_string(line_number_ + 1) + ": " + error);
    eof_ = true;
    return false;
  }
  if (n == 0) {
    eof_ = true;
    return false;
  }
  end_ += static_cast<size_t>(n);
  return true;
}

bool LineReader::Next(std::string_view* line) {
  if (!status_.ok()) return false;
  size_t search_from = begin_;
  while (true) {
    const void* found = std::memchr(buffer_.data() + search_from, '\n', end_ - search_from);
    if (found != nullptr) {
      const size_t newline = static_cast<const char*>(found) - buffer_.data();
      size_t line_end = newline;
      if (line_end > begin_ && buffer_[line_end - 1] == '\r') --line_end;
      *line = std::string_view(buffer_.data() + begin_, line_end - begin_);
      begin_ = newline + 1;
      ++line_number_;
      return true;
    }
    const size_t scanned = end_ - begin_;
    if (!Refill()) {
      if (!status_.ok()) return false;
      if (begin_ == end_) return false;
      // A last line without a newline.
      size_t line_end = end_;
      if (buffer_[line_end - 1] == '\r') --line_end;
      *line = std::string_view(buffer_.data() + begin_, line_end - begin_);
      begin_ = end_;
      ++line_number_;
      return true;
    }
    search_from = begin_ + scanned;
  }
}

}  // namespace hslam
