#ifndef HSLAM_CORE_LOG_REPLAY_H_
#define HSLAM_CORE_LOG_REPLAY_H_

#include <atomic>
#include <functional>

#include "core/sensor_data.h"
#include "core/status.h"

// Replays a log as the time-ordered message stream a live robot gives: wheel odometry,
// IMU readings and front-laser scans, each handed to a sink as it comes. A sink has
//   void AddOdometry(const OdometryReading&);
//   void AddImu(const ImuReading&);
//   Status AddScan(const LaserScan&);   // a failure ends the replay with it

namespace hslam {

// Front-laser (sensor 0) scans in `log`.
inline int CountFrontScans(const SensorLog& log) {
  int count = 0;
  for (const LaserScan& scan : log.scans) count += scan.sensor_id == 0 ? 1 : 0;
  return count;
}

// Feeds every event of `log` to `sink` in time order. Stops early (Ok) when `stop`
// becomes true; `progress`, when given, is called after each front-laser scan with (scans
// done, front-laser scans in the log).
template <typename Sink>
Status ReplayLog(const SensorLog& log, const std::atomic<bool>* stop,
                 const std::function<void(int done, int total)>* progress, Sink& sink) {
  const int total = progress != nullptr ? CountFrontScans(log) : 0;
  int done = 0;
  for (const SensorLog::Event& event : log.events) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    switch (event.kind) {
      case SensorLog::Kind::kOdometry:
        sink.AddOdometry(log.odometry[event.index]);
        break;
      case SensorLog::Kind::kImu:
        sink.AddImu(log.imu[event.index]);
        break;
      case SensorLog::Kind::kLaser: {
        const LaserScan& scan = log.scans[event.index];
        if (scan.sensor_id != 0) break;
        if (Status s = sink.AddScan(scan); !s.ok()) return s;
        ++done;
        if (progress != nullptr) (*progress)(done, total);
        break;
      }
    }
  }
  return Status::Ok();
}

}  // namespace hslam

#endif  // HSLAM_CORE_LOG_REPLAY_H_
