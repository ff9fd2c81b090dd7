#include "core/sensor_data.h"

#include <algorithm>

namespace hslam {

void SensorLog::BuildEventStream() {
  events.clear();
  events.reserve(scans.size() + odometry.size() + imu.size());
  for (std::uint32_t i = 0; i < odometry.size(); ++i)
    events.push_back({Kind::kOdometry, i, odometry[i].time_s});
  for (std::uint32_t i = 0; i < imu.size(); ++i) events.push_back({Kind::kImu, i, imu[i].time_s});
  for (std::uint32_t i = 0; i < scans.size(); ++i)
    events.push_back({Kind::kLaser, i, scans[i].time_s});
  const auto rank = [](Kind kind) { return kind == Kind::kLaser ? 1 : 0; };
  std::stable_sort(events.begin(), events.end(), [&](const Event& a, const Event& b) {
    if (a.time_s != b.time_s) return a.time_s < b.time_s;
    return rank(a.kind) < rank(b.kind);
  });
}

std::vector<const LaserScan*> SensorLog::ScansOf(int sensor_id) const {
  std::vector<const LaserScan*> out;
  out.reserve(scans.size());
  for (const LaserScan& scan : scans)
    if (scan.sensor_id == sensor_id) out.push_back(&scan);
  return out;
}

double SensorLog::Duration() const {
  if (events.empty()) return 0.0;
  return events.back().time_s - events.front().time_s;
}

}  // namespace hslam
