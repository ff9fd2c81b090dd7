#include "frontend/fastslam_runner.h"

#include "frontend/front_end.h"

namespace hslam::frontend {
namespace {

// The replay's sink: the front end.
class FrontEndSink {
 public:
  explicit FrontEndSink(FrontEnd* front_end) : front_end_(front_end) {}

  void AddOdometry(const OdometryReading& reading) { front_end_->AddOdometry(reading); }
  void AddImu(const ImuReading& reading) { front_end_->AddImu(reading); }
  Status AddScan(const LaserScan& scan) {
    front_end_->AddScan(scan);
    return Status::Ok();
  }

 private:
  FrontEnd* const front_end_;
};

}  // namespace

Status CheckInputs(const LogSource& log, MotionSource motion) {
  if (motion == MotionSource::kOdometry && log.counts().odometry == 0)
    return Status::InvalidInput("no odometry in log; use --motion laser (or an IMU mode)");
  const bool uses_imu = motion == MotionSource::kImuVelocity || motion == MotionSource::kImuPsm;
  if (uses_imu && log.counts().imu == 0)
    return Status::InvalidInput(std::string("no IMU messages in log; --motion ") +
                                MotionSourceName(motion) + " needs them");
  return Status::Ok();
}

Status RunFastSlam(const LogSource& log, const LaserOdometryOptions& laser_odometry,
                   FastSlam* filter, const RunControls& controls, LaserOdometryStats* track_stats) {
  if (Status s = CheckInputs(log, filter->options().motion); !s.ok()) return s;
  FrontEnd front_end(laser_odometry, filter);
  FrontEndSink sink(&front_end);
  const Status status = ReplayLog(log, controls, sink);
  if (track_stats != nullptr) *track_stats = front_end.track_stats();
  return status;
}

}  // namespace hslam::frontend
