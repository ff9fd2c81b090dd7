#ifndef HSLAM_FUZZ_FUZZ_SUPPORT_H_
#define HSLAM_FUZZ_FUZZ_SUPPORT_H_

#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/pose2.h"
#include "core/status.h"

namespace hslam::fuzz {

// A folder of this process's own, /tmp/hslam_fuzz_NAME_PID (the pid keeps fuzzers run in
// parallel apart), removed at exit. The parsers read paths, so each input is written here.
class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& name)
      : path_("/tmp/hslam_fuzz_" + name + "_" + std::to_string(::getpid())) {
    std::filesystem::create_directories(path_);
  }
  ~ScratchDirectory() {
    std::error_code error;
    std::filesystem::remove_all(path_, error);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Aborts (a finding) when a property every parser promises does not hold.
inline void Check(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "fuzz check failed: %s\n", what);
  std::abort();
}

// Replaces `path` with `size` bytes of `data`; a failure here is the harness's, not the
// parser's, but aborting makes it visible.
inline void WriteBytes(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  Check(file != nullptr, "cannot create the scratch file");
  if (size > 0) Check(std::fwrite(data, 1, size, file) == size, "cannot write the scratch file");
  Check(std::fclose(file) == 0, "cannot close the scratch file");
}

// Messages reach a terminal: one line, no carriage return.
inline bool OneLine(const std::string& message) {
  return message.find_first_of("\n\r") == std::string::npos;
}

// A failed read is a one-line InvalidInput that starts with the file it names.
inline void CheckError(const Status& status, const std::string& path) {
  Check(status.code() == Status::Code::kInvalidInput, "a parse error is not InvalidInput");
  Check(status.message().rfind(path, 0) == 0, "the error does not start with the file name");
  Check(OneLine(status.message()), "the error is not one line");
}

// The step every target repeats per input: writes the input to `path` (a ScratchDirectory
// file), reads it back with `read(path, &result)` into a default `Result`, then checks the
// outcome: `check(result)` when the read succeeds, CheckError when it fails.
template <typename Result, typename Read, typename CheckResult>
void ReadScratchInput(const std::string& path, const std::uint8_t* data, std::size_t size,
                      Read read, CheckResult check) {
  WriteBytes(path, data, size);
  Result result;
  const Status status = read(path, &result);
  if (status.ok()) {
    check(result);
  } else {
    CheckError(status, path);
  }
}

inline bool Finite(const Pose2& pose) {
  return std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.yaw);
}

}  // namespace hslam::fuzz

#endif  // HSLAM_FUZZ_FUZZ_SUPPORT_H_
