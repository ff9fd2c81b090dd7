#ifndef HSLAM_FRONTEND_FRONT_END_H_
#define HSLAM_FRONTEND_FRONT_END_H_

#include <optional>
#include <vector>

#include "core/odometry_interpolation.h"
#include "core/pose2.h"
#include "core/sensor_data.h"
#include "frontend/fastslam.h"
#include "frontend/imu_integrator.h"
#include "frontend/laser_odometry.h"

// The front end as a stream: messages in time order (wheel odometry, IMU readings,
// front-laser scans) in, the particle filter fed with the inputs its motion source needs:
// wheel odometry at each scan and laser odometry seeded by it (odometry), laser odometry
// seeded by nothing (laser) or by IMU dead reckoning (imu-psm), or IMU dead reckoning alone
// (imu-velocity). Holds no more of the stream than the odometry readings around the last
// scan.

namespace hslam::frontend {

class FrontEnd {
 public:
  // `filter` outlives the front end; its options choose the motion source.
  FrontEnd(const LaserOdometryOptions& laser_odometry, FastSlam* filter);

  // A wheel-odometry reading (ignored unless the motion source is odometry).
  void AddOdometry(const OdometryReading& reading);
  // An IMU reading (ignored unless the motion source uses the IMU).
  void AddImu(const ImuReading& reading);
  // Feeds a front-laser scan to the filter and returns the inputs it was given. Its
  // odometry: the pose the scan carries (FLASER, ROBOTLASER1: the robot's pose when it
  // logged it), else the readings so far interpolated at its time (the last one if none
  // is later yet).
  const FastSlamInput& AddScan(const LaserScan& scan);

  const LaserOdometryStats& track_stats() const { return odometry_.stats(); }

 private:
  FastSlam* const filter_;
  const MotionSource motion_;
  const bool uses_imu_;
  LaserOdometry odometry_;
  ImuIntegrator imu_;
  StreamOdometry wheel_;  // motion source odometry only
  int updates_seen_ = 0;
  FastSlamInput input_;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_FRONT_END_H_
