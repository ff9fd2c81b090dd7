#ifndef HSLAM_CORE_STATUS_H_
#define HSLAM_CORE_STATUS_H_

#include <string>
#include <utility>

namespace hslam {

// The outcome of an I/O or validation step. Errors carry a one-line reason that already
// names the file and, where it applies, the line ("intel.clf:12: bad range"). Only `main`
// turns a failed Status into an exit code: kInvalidInput is exit 2 (the user can fix the
// input), kIoError (the system refused a read or write the input asked for: a full disk, an
// I/O error; the reason carries the errno text) and kInternal are exit 1.
class Status {
 public:
  enum class Code { kOk, kInvalidInput, kIoError, kInternal };

  Status() = default;
  static Status Ok() { return Status(); }
  static Status InvalidInput(std::string message) {
    return Status(Code::kInvalidInput, std::move(message));
  }
  static Status IoError(std::string message) { return Status(Code::kIoError, std::move(message)); }
  static Status Internal(std::string message) {
    return Status(Code::kInternal, std::move(message));
  }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  Status(Code code, std::string message) : code_(code), message_(std::move(message)) {}

  Code code_ = Code::kOk;
  std::string message_;
};

}  // namespace hslam

#endif  // HSLAM_CORE_STATUS_H_
