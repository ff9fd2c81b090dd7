#include "frontend/front_end.h"

namespace hslam::frontend {
namespace {

LaserOdometryOptions ForMotion(LaserOdometryOptions options, MotionSource motion) {
  options.use_odometry = motion == MotionSource::kOdometry || motion == MotionSource::kImuPsm;
  // The calibration models wheel encoders, not an integrated IMU.
  options.calibration.enabled = options.calibration.enabled && motion == MotionSource::kOdometry;
  options.odometry_along_corridors =
      options.odometry_along_corridors && motion == MotionSource::kOdometry;
  return options;
}

}  // namespace

FrontEnd::FrontEnd(const LaserOdometryOptions& laser_odometry, FastSlam* filter)
    : filter_(filter),
      motion_(filter->options().motion),
      uses_imu_(motion_ == MotionSource::kImuVelocity || motion_ == MotionSource::kImuPsm),
      odometry_(ForMotion(laser_odometry, motion_)) {}

void FrontEnd::AddOdometry(const OdometryReading& reading) {
  if (motion_ == MotionSource::kOdometry) wheel_.Add(reading);
}

void FrontEnd::AddImu(const ImuReading& reading) {
  if (uses_imu_) imu_.AddReading(reading);
}

const FastSlamInput& FrontEnd::AddScan(const LaserScan& scan) {
  input_ = FastSlamInput{};
  if (motion_ == MotionSource::kOdometry) input_.odometry = wheel_.At(scan);
  if (uses_imu_ && filter_->stats().updates != updates_seen_) {
    // The filter's speed replaces the integrated one after every update (feedback).
    updates_seen_ = filter_->stats().updates;
    imu_.SetForwardSpeed(filter_->last_forward_speed_mps());
  }
  switch (motion_) {
    case MotionSource::kImuVelocity:
      input_.track = imu_.PoseAt(scan.time_s);
      break;
    case MotionSource::kImuPsm:
      input_.track = odometry_.Process(scan, imu_.PoseAt(scan.time_s));
      input_.psm = &odometry_.last_match();
      break;
    default:
      input_.track = odometry_.Process(scan, input_.odometry);
      input_.psm = &odometry_.last_match();
      input_.odometry = odometry_.last_odometry();  // calibrated
      break;
  }
  filter_->AddScan(scan, input_);
  return input_;
}

}  // namespace hslam::frontend
