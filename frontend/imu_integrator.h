#ifndef HSLAM_FRONTEND_IMU_INTEGRATOR_H_
#define HSLAM_FRONTEND_IMU_INTEGRATOR_H_

#include "core/pose2.h"
#include "core/sensor_data.h"

// Planar dead reckoning from an IMU alone, for robots without a kinematic model (the
// "generic SLAM with IMU and laser" paper): heading from the gyro, forward speed from the
// integrated forward acceleration. Integrated acceleration drifts without bound (a 0.02 m/s²
// bias is 6 m/s after five minutes), so the filter feeds its own speed estimate back after
// every update (SetForwardSpeed) and the IMU only has to bridge the time between updates.

namespace hslam::frontend {

class ImuIntegrator {
 public:
  // Integrates the last sample up to `reading`'s time, then holds `reading` (a sample
  // holds over [t_k, t_k+1), as the simulator and most IMU drivers report it). Samples
  // older than the current time are ignored.
  void AddReading(const ImuReading& reading);
  // Integrates the held sample up to time_s (if later) and returns the dead-reckoned pose.
  Pose2 PoseAt(double time_s);

  // Replaces the integrated forward speed (metres per second), e.g. by the filter's.
  void SetForwardSpeed(double speed_mps) { speed_mps_ = speed_mps; }
  double forward_speed_mps() const { return speed_mps_; }
  bool has_readings() const { return has_sample_; }

 private:
  void IntegrateTo(double time_s);

  Pose2 pose_;
  double speed_mps_ = 0.0;
  double time_s_ = 0.0;
  bool has_sample_ = false;
  ImuReading sample_;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_IMU_INTEGRATOR_H_
