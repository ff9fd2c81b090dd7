// libFuzzer target for the map_server reader (mapping/map_io.h): YAML plus the image it
// names. An input is split at the first kSeparator into DIR/map.yaml and DIR/map.pgm (no
// separator: all YAML, an empty image), so seeds are "YAML, separator, PGM or PNG bytes"
// whose YAML says `image: map.pgm`. Any input must give either a map that keeps the
// reader's promises or an InvalidInput naming the YAML.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz/fuzz_support.h"
#include "mapping/map_io.h"

namespace hslam::fuzz {
namespace {

constexpr std::string_view kSeparator = "\n@@PGM@@\n";

void CheckMap(const mapping::MapImage& map) {
  Check(!map.image.empty() && map.image.type() == CV_8UC1, "the image is not 8-bit grey");
  Check(map.image.cols <= mapping::kMaxMapImageSide && map.image.rows <= mapping::kMaxMapImageSide,
        "the image exceeds the size limit");
  Check(std::isfinite(map.resolution_m) && map.resolution_m > 0.0, "bad resolution");
  Check(Finite(map.origin), "the origin is not finite");
  Check(
      map.free_thresh >= 0.0 && map.free_thresh < map.occupied_thresh && map.occupied_thresh <= 1.0,
      "bad thresholds");
  const cv::Mat trinary = mapping::TrinaryImage(map);
  for (int r = 0; r < trinary.rows; ++r)
    for (int c = 0; c < trinary.cols; ++c) {
      const std::uint8_t v = trinary.at<std::uint8_t>(r, c);
      Check(v == 0 || v == 205 || v == 254, "a trinary cell is not 0, 205 or 254");
    }
}

}  // namespace
}  // namespace hslam::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hslam;
  static const fuzz::ScratchDirectory scratch("map");
  static const std::string yaml_path = scratch.File("map.yaml");
  static const std::string image_path = scratch.File("map.pgm");
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find(fuzz::kSeparator);
  const std::size_t yaml_size = split == std::string_view::npos ? size : split;
  const std::size_t image_begin =
      split == std::string_view::npos ? size : split + fuzz::kSeparator.size();
  fuzz::WriteBytes(image_path, data + image_begin, size - image_begin);
  fuzz::ReadScratchInput<mapping::MapImage>(yaml_path, data, yaml_size, mapping::ReadMapFiles,
                                            fuzz::CheckMap);
  return 0;
}
