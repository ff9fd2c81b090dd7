#include "core/log_source.h"

namespace hslam {

LoadedLogSource::LoadedLogSource(const SensorLog& log) : log_(log) {
  for (const LaserScan& scan : log.scans) counts_.front_scans += scan.sensor_id == 0 ? 1 : 0;
  counts_.odometry = static_cast<int>(log.odometry.size());
  counts_.imu = static_cast<int>(log.imu.size());
}

Status LoadedLogSource::Replay(const LogVisitor& visit) const {
  for (const SensorLog::Event& event : log_.events) {
    bool go_on = true;
    switch (event.kind) {
      case SensorLog::Kind::kOdometry:
        if (visit.odometry) go_on = visit.odometry(log_.odometry[event.index]);
        break;
      case SensorLog::Kind::kImu:
        if (visit.imu) go_on = visit.imu(log_.imu[event.index]);
        break;
      case SensorLog::Kind::kLaser: {
        const LaserScan& scan = log_.scans[event.index];
        if (scan.sensor_id == 0 && visit.scan) go_on = visit.scan(scan);
        break;
      }
    }
    if (!go_on) break;
  }
  return Status::Ok();
}

ScanListSource::ScanListSource(const std::vector<const LaserScan*>& scans) : scans_(scans) {
  counts_.front_scans = static_cast<int>(scans.size());
}

Status ScanListSource::Replay(const LogVisitor& visit) const {
  if (!visit.scan) return Status::Ok();
  for (const LaserScan* scan : scans_)
    if (!visit.scan(*scan)) break;
  return Status::Ok();
}

Status ForEachScan(const LogSource& source,
                   const std::function<bool(int index, const LaserScan& scan)>& visit) {
  int index = 0;
  LogVisitor visitor;
  visitor.scan = [&](const LaserScan& scan) { return visit(index++, scan); };
  return source.Replay(visitor);
}

}  // namespace hslam
