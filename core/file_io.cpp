#include "core/file_io.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace hslam {

Status WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) return Status::InvalidInput(path + ": cannot write: " + std::strerror(errno));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      return Status::InvalidInput(path + ": write failed: " + std::strerror(errno));
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    return Status::InvalidInput(path + ": cannot rename into place: " + reason);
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
