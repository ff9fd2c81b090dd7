#include "core/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace hslam {
namespace {

// write(2) until everything is out; false with errno set on failure.
bool WriteAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

void AppendFormatted(std::string* out, const char* format, ...) {
  char text[256];
  std::va_list args;
  va_start(args, format);
  std::va_list again;
  va_copy(again, args);
  const int length = std::vsnprintf(text, sizeof(text), format, args);
  va_end(args);
  if (length >= 0 && static_cast<std::size_t>(length) < sizeof(text)) {
    out->append(text, static_cast<std::size_t>(length));
  } else if (length >= 0) {
    const std::size_t start = out->size();
    out->resize(start + static_cast<std::size_t>(length) + 1);
    std::vsnprintf(out->data() + start, static_cast<std::size_t>(length) + 1, format, again);
    out->resize(start + static_cast<std::size_t>(length));
  }
  va_end(again);
}

mode_t ProcessUmask() {
  // umask(2) can only be read by setting it; done once, before any file is written.
  static const mode_t mask = [] {
    const mode_t previous = ::umask(0);
    ::umask(previous);
    return previous;
  }();
  return mask;
}

Status WriteFileAtomically(const std::string& path, const std::string& content) {
  std::string temporary = path + ".tmp.XXXXXX";
  // mkostemp opens with O_CREAT | O_EXCL: it never reuses an existing name or follows a
  // symlink planted at it; O_NOFOLLOW says so once more.
  const int fd = ::mkostemp(temporary.data(), O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return Status::IoError(path + ": cannot create: " + std::strerror(errno));
  const auto fail = [&](const char* what) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    ::unlink(temporary.c_str());
    return Status::IoError(path + ": " + what + ": " + reason);
  };
  if (::fchmod(fd, 0666 & ~ProcessUmask()) != 0) return fail("cannot set permissions");
  if (!WriteAll(fd, content.data(), content.size())) return fail("write failed");
  // Some file systems report a full disk only when the data reaches it.
  if (::fsync(fd) != 0) return fail("write failed");
  if (::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temporary.c_str());
    return Status::IoError(path + ": write failed: " + reason);
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temporary.c_str());
    return Status::IoError(path + ": cannot rename into place: " + reason);
  }
  return Status::Ok();
}

Status EnsureDirectory(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) return Status::Ok();
  if (std::filesystem::exists(path, error))
    return Status::InvalidInput(path + ": exists and is not a directory");
  std::filesystem::create_directories(path, error);
  if (error) return Status::InvalidInput(path + ": cannot create directory: " + error.message());
  return Status::Ok();
}

Status CheckReadableFile(const std::string& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) return Status::InvalidInput(path + ": no such file");
  if (std::filesystem::is_directory(status))
    return Status::InvalidInput(path + ": is a directory, not a file");
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return Status::InvalidInput(path + ": cannot open: " + std::strerror(errno));
  std::fclose(file);
  return Status::Ok();
}

}  // namespace hslam
