#include "bag/log_format.h"

#include <cstdio>
#include <filesystem>
#include <string_view>

namespace hslam::bag {
namespace {

constexpr std::string_view kMcapMagic("\x89MCAP0\r\n", 8);
constexpr std::string_view kRos1Magic("#ROSBAG V2.0\n", 13);
// How much of a file is looked at: a CARMEN log's first line is shorter.
constexpr std::size_t kProbeBytes = 4096;

bool StartsWith(std::string_view bytes, std::string_view prefix) {
  return bytes.substr(0, prefix.size()) == prefix;
}

// Text as CARMEN logs are: no NUL byte and few other control characters.
bool LooksLikeText(std::string_view bytes) {
  std::size_t control = 0;
  for (const char c : bytes) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u == 0) return false;
    control += u < 0x20 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v';
  }
  return control * 20 <= bytes.size();  // at most 5 %
}

}  // namespace

const char* LogFormatName(LogFormat format) {
  switch (format) {
    case LogFormat::kCarmen:
      return "CARMEN";
    case LogFormat::kMcap:
      return "MCAP";
    case LogFormat::kRos1Bag:
      return "ROS 1 bag";
    case LogFormat::kRosbag2:
      return "rosbag2 folder";
  }
  return "unknown";
}

Status DetectLogFormat(const std::string& path, LogFormat* format) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    if (std::filesystem::exists(std::filesystem::path(path) / "metadata.yaml", error)) {
      *format = LogFormat::kRosbag2;
      return Status::Ok();
    }
  }
  std::string bytes;
  if (std::FILE* file = std::fopen(path.c_str(), "rb"); file != nullptr) {
    bytes.resize(kProbeBytes);
    bytes.resize(std::fread(bytes.data(), 1, bytes.size(), file));
    std::fclose(file);
  }
  if (bytes.empty()) {  // missing, unreadable, a folder or empty: the text reader says which
    *format = LogFormat::kCarmen;
  } else if (StartsWith(bytes, kMcapMagic)) {
    *format = LogFormat::kMcap;
  } else if (StartsWith(bytes, kRos1Magic)) {
    *format = LogFormat::kRos1Bag;
  } else if (StartsWith(bytes, "\x1f\x8b") || StartsWith(bytes, "BZh") || LooksLikeText(bytes)) {
    *format = LogFormat::kCarmen;
  } else {
    return Status::InvalidInput(path +
                                ": byte 0: unknown log format (not CARMEN text, .gz or .bz2, "
                                "MCAP or a ROS bag)");
  }
  return Status::Ok();
}

}  // namespace hslam::bag
