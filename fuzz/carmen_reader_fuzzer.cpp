// libFuzzer target for the CARMEN log reader (core/carmen_reader.h), plain, gzip and
// bzip2: the LineReader picks the decoder from the first bytes, so .gz/.bz2 seeds in the
// corpus drive it into both decompressors. Any input must give either a log that keeps the
// reader's promises or an InvalidInput naming the file; a crash, a sanitizer report or a
// failed check below is a finding.
#include <cstddef>
#include <cstdint>

#include "core/carmen_reader.h"
#include "fuzz/fuzz_support.h"
#include "fuzz/sensor_log_checks.h"

namespace hslam::fuzz {
namespace {

void CheckLog(const SensorLog& log) {
  Check(!log.scans.empty() || !log.odometry.empty() || !log.imu.empty(),
        "a log read without error holds no message");
  Check(log.skipped_lines >= static_cast<int>(log.warnings.size()),
        "more warnings than skipped lines");
  CheckSensorLog(log);
}

}  // namespace
}  // namespace hslam::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hslam;
  static const fuzz::ScratchDirectory scratch("carmen");
  static const std::string path = scratch.File("input.clf");
  fuzz::ReadScratchInput<SensorLog>(
      path, data, size,
      [](const std::string& file, SensorLog* log) {
        return ReadCarmenLog(file, CarmenReaderOptions(), log);
      },
      fuzz::CheckLog);
  return 0;
}
