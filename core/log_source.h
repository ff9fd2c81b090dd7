#ifndef HSLAM_CORE_LOG_SOURCE_H_
#define HSLAM_CORE_LOG_SOURCE_H_

#include <functional>
#include <vector>

#include "core/sensor_data.h"
#include "core/status.h"

// A log as a run reads it: the time-ordered message stream of a live robot (wheel
// odometry, IMU readings, front-laser scans), replayable as often as a run needs it. A
// loaded SensorLog is one; a file re-read on each replay (CarmenLogStream) is another,
// whose memory is the messages in flight, not the log.

namespace hslam {

// Takes a log's messages one by one; a function that returns false stops the replay. An
// unset function skips its kind.
struct LogVisitor {
  std::function<bool(const OdometryReading&)> odometry;
  std::function<bool(const ImuReading&)> imu;
  std::function<bool(const LaserScan&)> scan;  // front laser (sensor 0) only
};

class LogSource {
 public:
  // What a replay hands on.
  struct Counts {
    int front_scans = 0;
    int odometry = 0;
    int imu = 0;
  };

  virtual ~LogSource() = default;
  virtual const Counts& counts() const = 0;
  // Every message in time order (at equal times odometry, then IMU, then scans, each in
  // the log's order), until a visitor's function returns false. Errors are the reader's.
  virtual Status Replay(const LogVisitor& visit) const = 0;
};

// A log file opened for replay: its messages, and what reading it found.
class RecordedLog : public LogSource {
 public:
  // What a whole read gives besides the messages (a stream keeps none of those): counts,
  // params, skipped lines and odometry jumps with their warnings, reordered messages.
  virtual const SensorLog& summary() const = 0;
  // From the first message to the last (seconds).
  virtual double duration_s() const = 0;
};

// A SensorLog in memory; it must outlive the source.
class LoadedLogSource final : public LogSource {
 public:
  explicit LoadedLogSource(const SensorLog& log);
  const Counts& counts() const override { return counts_; }
  Status Replay(const LogVisitor& visit) const override;

 private:
  const SensorLog& log_;
  Counts counts_;
};

// Scans alone, in the given order (which must be time order); they must outlive the source.
class ScanListSource final : public LogSource {
 public:
  explicit ScanListSource(const std::vector<const LaserScan*>& scans);
  const Counts& counts() const override { return counts_; }
  Status Replay(const LogVisitor& visit) const override;

 private:
  const std::vector<const LaserScan*>& scans_;
  Counts counts_;
};

// Replays the source's front-laser scans alone: visit(index from 0, scan) until it returns
// false.
Status ForEachScan(const LogSource& source,
                   const std::function<bool(int index, const LaserScan& scan)>& visit);

}  // namespace hslam

#endif  // HSLAM_CORE_LOG_SOURCE_H_
