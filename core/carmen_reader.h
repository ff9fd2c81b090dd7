#ifndef HSLAM_CORE_CARMEN_READER_H_
#define HSLAM_CORE_CARMEN_READER_H_

#include <functional>
#include <memory>
#include <string>

#include "core/log_source.h"
#include "core/sensor_data.h"
#include "core/status.h"

namespace hslam {

struct CarmenReaderOptions {
  // Fail on the first bad line instead of skipping it with a counted warning.
  bool strict = false;
  // How many skipped-line warnings are kept verbatim in SensorLog::warnings.
  int max_kept_warnings = 20;
  // Odometry that moves faster than this (m/s) from one pose to the next is a glitch or a
  // reset, not motion: the jump counts as no motion and later poses keep their motion
  // from there (a spike and its return cancel). 0 turns the check off.
  double max_odometry_speed_mps = 20.0;
};

// Reads a CARMEN log (plain, .gz or .bz2) into one time-ordered SensorLog.
// Messages: FLASER, RLASER, ROBOTLASER1/2 (with the laser offset from the robot pose),
// RAWLASER1..4, ODOM, PARAM and the IMU line of docs (IMU gyro_z accel_x accel_y t host t,
// or CARMEN's 13-value IMU message). When the log has no ODOM lines, odometry is taken
// from the poses carried by the laser messages. Errors name file:line; a file with no
// readable message at all is an error.
Status ReadCarmenLog(const std::string& path, const CarmenReaderOptions& options, SensorLog* log);

// Reads a CARMEN log message by message without keeping it, in file order (not sorted by
// time): memory is one message, whatever the log's length. Two passes: the first finds
// what legacy lasers (FLASER, RLASER) leave to the whole log (PARAM lines, the max-range
// code), so that the scans `visit` sees are those ReadCarmenLog gives. *summary gets all
// but the messages: counts, duration, params, skipped lines, jumps, reordered messages.
struct CarmenVisitor {
  std::function<void(const LaserScan&)> scan;
  std::function<void(const OdometryReading&)> odometry;
  std::function<void(const ImuReading&)> imu;
};
Status ScanCarmenLog(const std::string& path, const CarmenReaderOptions& options,
                     const CarmenVisitor& visit, SensorLog* summary);

// A CARMEN log as a LogSource: read again on each replay, in the order ReadCarmenLog gives,
// holding only the messages in flight (MessageReorderer), so memory does not grow with
// the log. Open() reads the file once for what the order needs: the PARAM lines and the
// legacy lasers' ranges, the counts, and how far messages stray from time order.
class CarmenLogStream final : public LogSource {
 public:
  // Errors as ReadCarmenLog's; a log without a front-laser scan opens.
  static Status Open(const std::string& path, const CarmenReaderOptions& options,
                     std::unique_ptr<CarmenLogStream>* stream);

  const Counts& counts() const override { return counts_; }
  Status Replay(const LogVisitor& visit) const override;

  // All that ReadCarmenLog gives but the messages and the event stream: counts, params,
  // skipped lines and jumps with their warnings, reordered messages.
  const SensorLog& summary() const { return summary_; }
  // From the first message to the last (SensorLog::Duration of the loaded log).
  double duration_s() const { return duration_s_; }
  // The largest lateness of a message in the file (seconds; 0 when in time order).
  double reorder_window_s() const { return window_s_; }

 private:
  CarmenLogStream(const std::string& path, const CarmenReaderOptions& options)
      : path_(path), options_(options) {}

  const std::string path_;
  const CarmenReaderOptions options_;
  Counts counts_;
  SensorLog summary_;
  double duration_s_ = 0.0;
  double window_s_ = 0.0;
  // No ODOM lines: front-laser scans' poses are the odometry.
  bool odometry_from_scans_ = false;
  // What FLASER and RLASER lack (their max range and mounting), per sensor 0 and 1.
  double legacy_range_max_m_[2] = {0.0, 0.0};
  Pose2 legacy_T_robot_laser_[2];
};

}  // namespace hslam

#endif  // HSLAM_CORE_CARMEN_READER_H_
