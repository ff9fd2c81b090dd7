#ifndef HSLAM_CORE_LINE_READER_H_
#define HSLAM_CORE_LINE_READER_H_

#include <cstdio>
#include <memory>
#include <string>
#include <string_view>

#include "core/status.h"

namespace hslam {

// Reads a text file line by line, decompressing gzip (zlib) or bzip2 (libbz2) on the fly;
// the format is told by the file's first bytes, not its name. Lines are returned without
// the end-of-line characters. Decompression errors end the stream with a Status naming
// the file and the line reached.
class LineReader {
 public:
  class Source;  // a decompressing byte source (internal)

  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  // Opens `path`; fails (with the reason) on a missing file, a directory or no permission.
  static Status Open(const std::string& path, std::unique_ptr<LineReader>* reader);

  // Sets `line` to the next line (valid until the next call). False at the end of the
  // data or on an error: then status() tells which.
  bool Next(std::string_view* line);
  const Status& status() const { return status_; }
  // 1-based number of the line last returned.
  int line_number() const { return line_number_; }
  const std::string& path() const { return path_; }
  const char* compression() const;

 private:
  LineReader(std::string path, std::unique_ptr<Source> source);
  bool Refill();

  std::string path_;
  std::unique_ptr<Source> source_;
  std::string buffer_;
  size_t begin_ = 0;  // first unread byte in buffer_
  size_t end_ = 0;    // one past the last valid byte
  bool eof_ = false;
  int line_number_ = 0;
  Status status_;
};

}  // namespace hslam

#endif  // HSLAM_CORE_LINE_READER_H_
