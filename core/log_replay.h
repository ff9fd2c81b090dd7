#ifndef HSLAM_CORE_LOG_REPLAY_H_
#define HSLAM_CORE_LOG_REPLAY_H_

#include <atomic>
#include <functional>

#include "core/resource_usage.h"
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

// What the caller of a run over a log controls: when it stops, and what it hears.
struct RunControls {
  // The run stops early, with the scans so far, once this becomes true.
  const std::atomic<bool>* stop = nullptr;
  // After each front-laser scan: (scans done, front-laser scans in the log).
  std::function<void(int done, int total)> progress;
  // After each front-laser scan: its number (from 0) and the milliseconds it took.
  std::function<void(int scan, double ms)> on_scan;
};

// Feeds every event of `log` to `sink` in time order, as `controls` say.
template <typename Sink>
Status ReplayLog(const SensorLog& log, const RunControls& controls, Sink& sink) {
  const int total = controls.progress ? CountFrontScans(log) : 0;
  int done = 0;
  for (const SensorLog::Event& event : log.events) {
    if (controls.stop != nullptr && controls.stop->load(std::memory_order_relaxed)) break;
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
        const Stopwatch stopwatch;
        if (Status s = sink.AddScan(scan); !s.ok()) return s;
        if (controls.on_scan) controls.on_scan(done, stopwatch.ElapsedMs());
        ++done;
        if (controls.progress) controls.progress(done, total);
        break;
      }
    }
  }
  return Status::Ok();
}

}  // namespace hslam

#endif  // HSLAM_CORE_LOG_REPLAY_H_
