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

namespace hslam::fuzz {
namespace {

void CheckLog(const SensorLog& log) {
  Check(!log.scans.empty(), "a bag read without error holds no scan");
  Check(log.events.size() == log.scans.size() + log.odometry.size() + log.imu.size(),
        "the event stream misses messages");
  for (std::size_t i = 1; i < log.events.size(); ++i)
    Check(log.events[i - 1].time_s <= log.events[i].time_s, "events are not in time order");
  for (const LaserScan& scan : log.scans) {
    Check(scan.size() > 0, "a scan without beams");
    Check(std::isfinite(scan.time_s), "a scan time is not finite");
    Check(std::isfinite(scan.angle_min_rad) && std::isfinite(scan.angle_increment_rad),
          "scan angles are not finite");
    Check(std::isfinite(scan.Bearing(scan.size() - 1)), "a beam bearing is not finite");
    Check(std::isfinite(scan.range_max_m) && scan.range_max_m > 0.0,
          "the maximum range is not positive and finite");
    Check(scan.range_min_m >= 0.0 && scan.range_min_m < scan.range_max_m, "bad range limits");
    Check(Finite(scan.T_robot_laser), "the laser mounting is not finite");
    for (const float r : scan.ranges_m)
      Check(std::isnan(r) || (std::isfinite(r) && r > 0.0f), "an invalid beam is not NaN");
  }
  for (const OdometryReading& odometry : log.odometry)
    Check(std::isfinite(odometry.time_s) && Finite(odometry.pose) &&
              std::isfinite(odometry.tv_mps) && std::isfinite(odometry.rv_radps),
          "odometry is not finite");
  for (const ImuReading& imu : log.imu)
    Check(std::isfinite(imu.time_s) && std::isfinite(imu.gyro_z_radps) &&
              std::isfinite(imu.accel_x_mps2) && std::isfinite(imu.accel_y_mps2),
          "an IMU reading is not finite");
  for (const std::string& warning : log.warnings)
    Check(OneLine(warning), "a warning is not one line");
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
