#include "core/odometry_interpolation.h"

#include <algorithm>

namespace hslam {

Pose2 OdometryAt(const std::vector<OdometryReading>& odometry, double time_s) {
  const auto after =
      std::lower_bound(odometry.begin(), odometry.end(), time_s,
                       [](const OdometryReading& reading, double t) { return reading.time_s < t; });
  if (after == odometry.begin()) return odometry.front().pose;
  if (after == odometry.end()) return odometry.back().pose;
  const OdometryReading& before = *(after - 1);
  const double span = after->time_s - before.time_s;
  if (span <= 0.0) return after->pose;
  return Interpolate(before.pose, after->pose, (time_s - before.time_s) / span);
}

Trajectory OdometryAtScans(const SensorLog& log, int sensor_id) {
  Trajectory trajectory;
  if (log.odometry.empty()) return trajectory;  // odom poses of scans are in odometry too
  trajectory.reserve(log.scans.size());
  for (const LaserScan& scan : log.scans)
    if (scan.sensor_id == sensor_id)
      trajectory.push_back(
          {scan.time_s, scan.odom_pose ? *scan.odom_pose : OdometryAt(log.odometry, scan.time_s)});
  return trajectory;
}

Status OdometryAtScans(const LogSource& log, Trajectory* trajectory) {
  trajectory->clear();
  if (log.counts().odometry == 0) return Status::Ok();
  // Scans without a pose of their own are placed once every reading is in: one may need
  // the reading after it. The readings are small; the scans are not kept.
  std::vector<OdometryReading> readings;
  std::vector<std::size_t> unplaced;
  trajectory->reserve(log.counts().front_scans);
  LogVisitor visit;
  visit.odometry = [&](const OdometryReading& reading) {
    readings.push_back(reading);
    return true;
  };
  visit.scan = [&](const LaserScan& scan) {
    if (!scan.odom_pose) unplaced.push_back(trajectory->size());
    trajectory->push_back({scan.time_s, scan.odom_pose.value_or(Pose2())});
    return true;
  };
  if (Status s = log.Replay(visit); !s.ok()) return s;
  for (const std::size_t i : unplaced)
    (*trajectory)[i].pose = OdometryAt(readings, (*trajectory)[i].time_s);
  return Status::Ok();
}

std::optional<Pose2> StreamOdometry::At(const LaserScan& scan) {
  std::optional<Pose2> pose = scan.odom_pose;
  if (!pose && !readings_.empty()) pose = OdometryAt(readings_, scan.time_s);
  // A later scan (at this time or after) interpolates from the last two readings at or
  // before this one on: two, so that one at exactly its time still has one before it.
  const auto after =
      std::upper_bound(readings_.begin(), readings_.end(), scan.time_s,
                       [](double t, const OdometryReading& reading) { return t < reading.time_s; });
  if (after - readings_.begin() > 2) readings_.erase(readings_.begin(), after - 2);
  return pose;
}

}  // namespace hslam
