#include "mapping/map_io.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string_view>
#include <vector>

#include "core/file_io.h"
#include "core/image_codec.h"
#include "core/text_parsing.h"

namespace hslam::mapping {
namespace {

namespace fs = std::filesystem;

constexpr double kMinResolutionM = 1e-4;
constexpr double kMaxResolutionM = 10.0;
// A map YAML is a few hundred bytes; a bigger file is almost surely the wrong one.
constexpr std::uintmax_t kMaxYamlBytes = 1 << 20;

// Shortest text that parses back to exactly `value` (std::to_chars round-trip guarantee).
std::string FormatDouble(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

const char* ModeName(MapMode mode) {
  switch (mode) {
    case MapMode::kScale:
      return "scale";
    case MapMode::kRaw:
      return "raw";
    case MapMode::kTrinary:
      break;
  }
  return "trinary";
}

Status CheckMapValues(const std::string& where, double resolution_m, const Pose2& origin,
                      double occupied_thresh, double free_thresh) {
  if (!(resolution_m >= kMinResolutionM && resolution_m <= kMaxResolutionM))
    return Status::InvalidInput(where + "key 'resolution' = " + FormatDouble(resolution_m) +
                                ": must be between 0.0001 and 10 m per pixel");
  if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.yaw))
    return Status::InvalidInput(where + "key 'origin': values must be finite");
  if (!(occupied_thresh >= 0.0 && occupied_thresh <= 1.0))
    return Status::InvalidInput(where + "key 'occupied_thresh' = " + FormatDouble(occupied_thresh) +
                                ": must be in [0, 1]");
  if (!(free_thresh >= 0.0 && free_thresh <= 1.0))
    return Status::InvalidInput(where + "key 'free_thresh' = " + FormatDouble(free_thresh) +
                                ": must be in [0, 1]");
  if (!(free_thresh < occupied_thresh))
    return Status::InvalidInput(
        where + "key 'free_thresh' = " + FormatDouble(free_thresh) +
        ": must be below occupied_thresh = " + FormatDouble(occupied_thresh));
  return Status::Ok();
}

Status CheckImageSize(const std::string& where, int cols, int rows) {
  if (cols <= 0 || rows <= 0 || cols > kMaxMapImageSide || rows > kMaxMapImageSide)
    return Status::InvalidInput(where + std::to_string(cols) + " x " + std::to_string(rows) +
                                " pixels: each side must be 1.." +
                                std::to_string(kMaxMapImageSide));
  return Status::Ok();
}

// One line of a scalar for messages: "'abc'", or the node kind when it is not a scalar.
std::string Describe(const YAML::Node& node) {
  if (node.IsScalar()) {
    std::string text = node.Scalar();
    if (text.size() > 40) text = text.substr(0, 40) + "...";
    for (char& c : text)
      if (c == '\n' || c == '\r') c = ' ';
    return "'" + text + "'";
  }
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

bool Present(const YAML::Node& node) { return node.IsDefined() && !node.IsNull(); }

Status Missing(const std::string& where, const char* key) {
  return Status::InvalidInput(where + "missing key '" + key + "'");
}

Status ReadNumber(const YAML::Node& node, const std::string& what, const std::string& where,
                  double* value) {
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, *value) || !std::isfinite(*value))
    return Status::InvalidInput(where + what + ": expected a finite number, got " + Describe(node));
  return Status::Ok();
}

Status ReadNumberKey(const YAML::Node& root, const char* key, const std::string& where,
                     double* value) {
  const YAML::Node node = root[key];
  if (!Present(node)) return Missing(where, key);
  return ReadNumber(node, std::string("key '") + key + "'", where, value);
}

// The first bytes of the image file, for the size check before decoding.
std::string ReadHead(const std::string& path, std::size_t bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string head(bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(bytes));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return head;
}

// Width and height from a PGM/PPM or PNG header without decoding it, so that a corrupt or
// hostile header claiming 10^5 × 10^5 pixels is refused before OpenCV allocates them.
// False when the format is not one of these (the decoder then decides).
bool PeekImageSize(const std::string& head, std::int64_t* cols, std::int64_t* rows) {
  static const char kPngSignature[] = "\x89PNG\r\n\x1a\n";
  if (head.size() >= 24 && head.compare(0, 8, kPngSignature, 8) == 0 &&
      head.compare(12, 4, "IHDR") == 0) {
    const auto be32 = [&head](std::size_t at) {
      std::int64_t v = 0;
      for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(head[at + i]);
      return v;
    };
    *cols = be32(16);
    *rows = be32(20);
    return true;
  }
  if (head.size() < 3 || head[0] != 'P' || head[1] < '1' || head[1] > '6') return false;
  // Netpbm header: magic, then width and height as decimal tokens; '#' starts a comment.
  std::int64_t values[2] = {0, 0};
  std::size_t at = 2;
  for (std::int64_t& v : values) {
    while (at < head.size() &&
           (std::isspace(static_cast<unsigned char>(head[at])) || head[at] == '#')) {
      if (head[at] == '#') {
        while (at < head.size() && head[at] != '\n') ++at;
      } else {
        ++at;
      }
    }
    std::size_t digits = 0;
    while (at < head.size() && std::isdigit(static_cast<unsigned char>(head[at])) && digits < 12) {
      v = v * 10 + (head[at] - '0');
      ++at;
      ++digits;
    }
    if (digits == 0) return false;
  }
  *cols = values[0];
  *rows = values[1];
  return true;
}

Status ReadImage(const std::string& path, const std::string& where, cv::Mat* image) {
  Status status = CheckReadableFile(path);
  if (!status.ok()) return Status::InvalidInput(where + "key 'image': " + status.message());
  std::int64_t cols = 0, rows = 0;
  if (PeekImageSize(ReadHead(path, 512), &cols, &rows) &&
      (cols <= 0 || rows <= 0 || cols > kMaxMapImageSide || rows > kMaxMapImageSide)) {
    return Status::InvalidInput(
        where + "image " + path + ": header claims " + std::to_string(cols) + " x " +
        std::to_string(rows) + " pixels; each side must be 1.." + std::to_string(kMaxMapImageSide));
  }
  {
    // OpenCV prints its own decoder errors to std::cerr ("imread_(…): can't read data: …")
    // before returning an empty image; the one line the user gets is ours, below.
    std::ostringstream swallowed;
    std::streambuf* const cerr_buffer = std::cerr.rdbuf(swallowed.rdbuf());
    const Status read = ReadImageFile(path, cv::IMREAD_GRAYSCALE, image);
    std::cerr.rdbuf(cerr_buffer);
    if (!read.ok()) return read;
  }
  if (image->empty())
    return Status::InvalidInput(where + "image " + path + ": cannot be decoded as PGM or PNG");
  return CheckImageSize(where + "image " + path + ": ", image->cols, image->rows);
}

// Nodes are only ever copy-constructed here: yaml-cpp's Node::operator= rebinds the
// assigned node inside the document (and throws for a missing key).
Status ParseMapYaml(const YAML::Node& root, const std::string& yaml_path, MapImage* map,
                    std::string* image_name) {
  const std::string where = yaml_path + ": ";
  if (!root.IsMap()) return Status::InvalidInput(where + "not a YAML map of map_server keys");

  const YAML::Node image = root["image"];
  if (!Present(image)) return Missing(where, "image");
  if (!image.IsScalar() || image.Scalar().empty())
    return Status::InvalidInput(where + "key 'image': expected a file name, got " +
                                Describe(image));
  *image_name = image.Scalar();

  Status status = ReadNumberKey(root, "resolution", where, &map->resolution_m);
  if (!status.ok()) return status;

  const YAML::Node origin = root["origin"];
  if (!Present(origin)) return Missing(where, "origin");
  if (!origin.IsSequence() || origin.size() != 3)
    return Status::InvalidInput(where + "key 'origin': expected [x, y, yaw], got " +
                                Describe(origin));
  double xyyaw[3];
  for (std::size_t i = 0; i < 3; ++i) {
    status = ReadNumber(origin[i], "key 'origin' element " + std::to_string(i), where, &xyyaw[i]);
    if (!status.ok()) return status;
  }
  map->origin = Pose2(xyyaw[0], xyyaw[1], xyyaw[2]);

  if (!(status = ReadNumberKey(root, "occupied_thresh", where, &map->occupied_thresh)).ok())
    return status;
  if (!(status = ReadNumberKey(root, "free_thresh", where, &map->free_thresh)).ok()) return status;

  const YAML::Node negate = root["negate"];
  if (!Present(negate)) return Missing(where, "negate");
  int negate_int = 0;
  bool negate_bool = false;
  if (negate.IsScalar() && YAML::convert<int>::decode(negate, negate_int) &&
      (negate_int == 0 || negate_int == 1)) {
    map->negate = negate_int == 1;
  } else if (negate.IsScalar() && YAML::convert<bool>::decode(negate, negate_bool)) {
    map->negate = negate_bool;
  } else {
    return Status::InvalidInput(where + "key 'negate': expected 0, 1, true or false, got " +
                                Describe(negate));
  }

  map->mode = MapMode::kTrinary;
  const YAML::Node mode = root["mode"];
  if (Present(mode)) {
    const std::string name = mode.IsScalar() ? mode.Scalar() : "";
    if (name == "trinary") {
      map->mode = MapMode::kTrinary;
    } else if (name == "scale") {
      map->mode = MapMode::kScale;
    } else if (name == "raw") {
      map->mode = MapMode::kRaw;
    } else {
      return Status::InvalidInput(where + "key 'mode': expected trinary, scale or raw, got " +
                                  Describe(mode));
    }
  }
  return CheckMapValues(where, map->resolution_m, map->origin, map->occupied_thresh,
                        map->free_thresh);
}

}  // namespace

Status WriteMapFiles(const std::string& yaml_path, const MapImage& map) {
  const std::string where = yaml_path + ": ";
  if (map.image.empty() || map.image.type() != CV_8UC1)
    return Status::InvalidInput(where + "map image must be a non-empty 8-bit single-channel image");
  Status status = CheckImageSize(where + "map image ", map.image.cols, map.image.rows);
  if (!status.ok()) return status;
  status =
      CheckMapValues(where, map.resolution_m, map.origin, map.occupied_thresh, map.free_thresh);
  if (!status.ok()) return status;

  const fs::path yaml_file(yaml_path);
  fs::path image_file = yaml_file;
  image_file.replace_extension(".pgm");
  if (yaml_file.filename().empty() || image_file == yaml_file)
    return Status::InvalidInput(where + "expected a .yaml file name");
  if (yaml_file.has_parent_path()) {
    status = EnsureDirectory(yaml_file.parent_path().string());
    if (!status.ok()) return status;
  }

  std::vector<std::uint8_t> pgm;
  if (Status s = EncodeImage(".pgm", map.image, &pgm, {cv::IMWRITE_PXM_BINARY, 1}); !s.ok())
    return Status::Internal(image_file.string() + ": " + s.message());
  status = WriteFileAtomically(image_file.string(), std::string(pgm.begin(), pgm.end()));
  if (!status.ok()) return status;

  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "image" << YAML::Value << image_file.filename().string();
  out << YAML::Key << "mode" << YAML::Value << ModeName(map.mode);
  out << YAML::Key << "resolution" << YAML::Value << FormatDouble(map.resolution_m);
  out << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << FormatDouble(map.origin.x) << FormatDouble(map.origin.y) << FormatDouble(map.origin.yaw)
      << YAML::EndSeq;
  out << YAML::Key << "negate" << YAML::Value << (map.negate ? 1 : 0);
  out << YAML::Key << "occupied_thresh" << YAML::Value << FormatDouble(map.occupied_thresh);
  out << YAML::Key << "free_thresh" << YAML::Value << FormatDouble(map.free_thresh);
  out << YAML::EndMap;
  if (!out.good()) return Status::Internal(where + "YAML emitter: " + out.GetLastError());
  return WriteFileAtomically(yaml_path, std::string(out.c_str()) + "\n");
}

namespace {

// ReadMapFiles without the message clean-up.
Status ReadMap(const std::string& yaml_path, MapImage* map) {
  Status status = CheckReadableFile(yaml_path);
  if (!status.ok()) return status;
  const std::string where = yaml_path + ": ";
  std::error_code error;
  const std::uintmax_t bytes = fs::file_size(yaml_path, error);
  if (error || bytes > kMaxYamlBytes)
    return Status::InvalidInput(where + "too large to be a map YAML (" + std::to_string(bytes) +
                                " bytes)");
  std::ifstream in(yaml_path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) return Status::InvalidInput(where + "read failed");

  MapImage result;
  std::string image_name;
  // yaml-cpp reports through exceptions; this I/O boundary turns them into a Status.
  try {
    const YAML::Node root = YAML::Load(text);
    status = ParseMapYaml(root, yaml_path, &result, &image_name);
  } catch (const YAML::Exception& e) {
    const std::string line = e.mark.is_null() ? "" : ":" + std::to_string(e.mark.line + 1);
    return Status::InvalidInput(yaml_path + line + ": YAML error: " + e.msg);
  } catch (const std::exception& e) {
    return Status::InvalidInput(where + "cannot parse YAML: " + e.what());
  }
  if (!status.ok()) return status;

  fs::path image_path(image_name);
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  status = ReadImage(image_path.lexically_normal().string(), where, &result.image);
  if (!status.ok()) return status;
  *map = std::move(result);
  return Status::Ok();
}

}  // namespace

Status ReadMapFiles(const std::string& yaml_path, MapImage* map) {
  const Status status = ReadMap(yaml_path, map);
  if (status.ok()) return status;
  return status.code() == Status::Code::kInternal
             ? Status::Internal(PrintableText(status.message()))
             : Status::InvalidInput(PrintableText(status.message()));
}

cv::Mat TrinaryImage(const MapImage& map) {
  cv::Mat out(map.image.size(), CV_8UC1);
  std::uint8_t table[256];
  for (int v = 0; v < 256; ++v) {
    double p = map.negate ? v / 255.0 : (255 - v) / 255.0;
    if (map.mode == MapMode::kRaw) p = v <= 100 ? v / 100.0 : -1.0;
    std::uint8_t value = kUnknownPixel;
    if (p > map.occupied_thresh) {
      value = kOccupiedPixel;
    } else if (p >= 0.0 && p < map.free_thresh) {
      value = kFreePixel;
    }
    table[v] = value;
  }
  for (int r = 0; r < map.image.rows; ++r) {
    const std::uint8_t* in = map.image.ptr<std::uint8_t>(r);
    std::uint8_t* o = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < map.image.cols; ++c) o[c] = table[in[c]];
  }
  return out;
}

}  // namespace hslam::mapping
