#include "frontend/fastslam_runner.h"

#include "core/odometry_interpolation.h"
#include "core/resource_usage.h"
#include "frontend/imu_integrator.h"

namespace hslam::frontend {
namespace {

int CountFrontScans(const SensorLog& log) {
  int count = 0;
  for (const LaserScan& scan : log.scans) count += scan.sensor_id == 0 ? 1 : 0;
  return count;
}

}  // namespace

Status RunFastSlam(const SensorLog& log, const LaserOdometryOptions& laser_odometry,
                   FastSlam* filter, std::vector<double>* scan_ms, const std::atomic<bool>* stop,
                   const std::function<void(int done, int total)>* progress,
                   const AfterScanHook* after_scan, LaserOdometryStats* track_stats) {
  const MotionSource motion = filter->options().motion;
  const bool uses_imu = motion == MotionSource::kImuVelocity || motion == MotionSource::kImuPsm;
  if (motion == MotionSource::kOdometry && log.odometry.empty())
    return Status::InvalidInput("no odometry in log; use --motion laser (or an IMU mode)");
  if (uses_imu && log.imu.empty())
    return Status::InvalidInput(std::string("no IMU messages in log; --motion ") +
                                MotionSourceName(motion) + " needs them");
  const Trajectory wheel = motion == MotionSource::kOdometry ? OdometryAtScans(log) : Trajectory{};
  LaserOdometryOptions lo_options = laser_odometry;
  lo_options.use_odometry = motion == MotionSource::kOdometry || motion == MotionSource::kImuPsm;
  // The calibration models wheel encoders, not an integrated IMU.
  lo_options.calibration.enabled =
      lo_options.calibration.enabled && motion == MotionSource::kOdometry;
  lo_options.odometry_along_corridors =
      lo_options.odometry_along_corridors && motion == MotionSource::kOdometry;
  LaserOdometry odometry(lo_options);
  ImuIntegrator imu;
  int updates_seen = 0;
  std::size_t scan_number = 0;
  const int total = progress != nullptr ? CountFrontScans(log) : 0;
  for (const SensorLog::Event& event : log.events) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    if (event.kind == SensorLog::Kind::kImu) {
      if (uses_imu) imu.AddReading(log.imu[event.index]);
      continue;
    }
    if (event.kind != SensorLog::Kind::kLaser) continue;
    const LaserScan& scan = log.scans[event.index];
    if (scan.sensor_id != 0) continue;
    const Stopwatch stopwatch;
    FastSlamInput input;
    if (scan_number < wheel.size()) input.odometry = wheel[scan_number].pose;
    ++scan_number;
    if (uses_imu) {
      // The filter's speed replaces the integrated one after every update (feedback).
      if (filter->stats().updates != updates_seen) {
        updates_seen = filter->stats().updates;
        imu.SetForwardSpeed(filter->last_forward_speed_mps());
      }
    }
    switch (motion) {
      case MotionSource::kImuVelocity:
        input.track = imu.PoseAt(scan.time_s);
        break;
      case MotionSource::kImuPsm:
        input.track = odometry.Process(scan, imu.PoseAt(scan.time_s));
        input.psm = &odometry.last_match();
        break;
      default:
        input.track = odometry.Process(scan, input.odometry);
        input.psm = &odometry.last_match();
        input.odometry = odometry.last_odometry();  // calibrated
        break;
    }
    filter->AddScan(scan, input);
    if (after_scan != nullptr)
      if (Status s = (*after_scan)(static_cast<int>(scan_number) - 1, scan, input); !s.ok())
        return s;
    if (scan_ms != nullptr) scan_ms->push_back(stopwatch.ElapsedMs());
    if (progress != nullptr) (*progress)(static_cast<int>(scan_number), total);
  }
  if (track_stats != nullptr) *track_stats = odometry.stats();
  return Status::Ok();
}

}  // namespace hslam::frontend
