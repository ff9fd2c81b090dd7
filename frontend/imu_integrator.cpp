#include "frontend/imu_integrator.h"

#include <cmath>

namespace hslam::frontend {

void ImuIntegrator::AddReading(const ImuReading& reading) {
  if (!std::isfinite(reading.time_s) || !std::isfinite(reading.gyro_z_radps) ||
      !std::isfinite(reading.accel_x_mps2))
    return;
  if (!has_sample_) {
    time_s_ = reading.time_s;
  } else {
    if (reading.time_s < time_s_) return;
    IntegrateTo(reading.time_s);
  }
  sample_ = reading;
  has_sample_ = true;
}

Pose2 ImuIntegrator::PoseAt(double time_s) {
  if (has_sample_) IntegrateTo(time_s);
  return pose_;
}

// Midpoint rule over one interval: the heading at mid-interval sets the direction of travel,
// the speed at mid-interval its length.
void ImuIntegrator::IntegrateTo(double time_s) {
  const double dt = time_s - time_s_;
  if (!(dt > 0.0)) return;
  const double yaw_mid = pose_.yaw + 0.5 * sample_.gyro_z_radps * dt;
  const double speed_mid = speed_mps_ + 0.5 * sample_.accel_x_mps2 * dt;
  pose_ =
      Pose2(pose_.x + speed_mid * dt * std::cos(yaw_mid),
            pose_.y + speed_mid * dt * std::sin(yaw_mid), pose_.yaw + sample_.gyro_z_radps * dt);
  speed_mps_ += sample_.accel_x_mps2 * dt;
  time_s_ = time_s;
}

}  // namespace hslam::frontend
