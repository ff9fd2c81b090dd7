#ifndef HSLAM_CORE_LOG_REPLAY_H_
#define HSLAM_CORE_LOG_REPLAY_H_

#include <atomic>
#include <functional>

#include "core/log_source.h"
#include "core/resource_usage.h"
#include "core/sensor_data.h"
#include "core/status.h"

// Replays a log as the time-ordered message stream a live robot gives: wheel odometry,
// IMU readings and front-laser scans, each handed to a sink as it comes. A sink has
//   void AddOdometry(const OdometryReading&);
//   void AddImu(const ImuReading&);
//   Status AddScan(const LaserScan&);   // a failure ends the replay with it

namespace hslam {

// What the caller of a run over a log controls: when it stops, and what it hears.
struct RunControls {
  // The run stops early, with the scans so far, once this becomes true.
  const std::atomic<bool>* stop = nullptr;
  // After each front-laser scan: (scans done, front-laser scans in the log).
  std::function<void(int done, int total)> progress;
  // After each front-laser scan: its number (from 0) and the milliseconds it took.
  std::function<void(int scan, double ms)> on_scan;
};

// Feeds every message of `source` to `sink` in time order, as `controls` say; a reader's
// error or the sink's failure ends the replay with it.
template <typename Sink>
Status ReplayLog(const LogSource& source, const RunControls& controls, Sink& sink) {
  const int total = source.counts().front_scans;
  const auto stopped = [&controls] {
    return controls.stop != nullptr && controls.stop->load(std::memory_order_relaxed);
  };
  int done = 0;
  Status failure = Status::Ok();
  LogVisitor visit;
  visit.odometry = [&](const OdometryReading& reading) {
    if (stopped()) return false;
    sink.AddOdometry(reading);
    return true;
  };
  visit.imu = [&](const ImuReading& reading) {
    if (stopped()) return false;
    sink.AddImu(reading);
    return true;
  };
  visit.scan = [&](const LaserScan& scan) {
    if (stopped()) return false;
    const Stopwatch stopwatch;
    failure = sink.AddScan(scan);
    if (!failure.ok()) return false;
    if (controls.on_scan) controls.on_scan(done, stopwatch.ElapsedMs());
    ++done;
    if (controls.progress) controls.progress(done, total);
    return true;
  };
  if (Status s = source.Replay(visit); !s.ok()) return s;
  return failure;
}

// ReplayLog over a log in memory.
template <typename Sink>
Status ReplayLog(const SensorLog& log, const RunControls& controls, Sink& sink) {
  return ReplayLog(LoadedLogSource(log), controls, sink);
}

}  // namespace hslam

#endif  // HSLAM_CORE_LOG_REPLAY_H_
