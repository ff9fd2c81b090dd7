// libFuzzer target for the MCAP bag reader (bag/bag_reader.h over bag/mcap_reader.h): the
// records, the chunks (none, lz4, zstd: seeds of each drive it into both decompressors),
// the topic choice and the message decoders. Any input must give either a log that keeps
// the reader's promises or a one-line InvalidInput naming the file; a crash, a sanitizer
// report or a failed check below is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "bag/bag_reader.h"
#include "fuzz/fuzz_support.h"
#include "fuzz/sensor_log_checks.h"

namespace hslam::fuzz {
namespace {

// Beyond every reader's promises: a bag's scans have range limits in order, and its
// odometry carries finite velocities.
void CheckLog(const SensorLog& log) {
  Check(!log.scans.empty(), "a bag read without error holds no scan");
  CheckSensorLog(log);
  for (const LaserScan& scan : log.scans)
    Check(scan.range_min_m >= 0.0 && scan.range_min_m < scan.range_max_m, "bad range limits");
  for (const OdometryReading& odometry : log.odometry)
    Check(std::isfinite(odometry.tv_mps) && std::isfinite(odometry.rv_radps),
          "odometry velocities are not finite");
}

}  // namespace
}  // namespace hslam::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hslam;
  static const fuzz::ScratchDirectory scratch("mcap");
  static const std::string path = scratch.File("input.mcap");
  fuzz::ReadScratchInput<SensorLog>(
      path, data, size,
      [](const std::string& file, SensorLog* log) {
        return bag::ReadBagLog(file, bag::BagReaderOptions(), log);
      },
      fuzz::CheckLog);
  return 0;
}
