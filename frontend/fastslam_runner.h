#ifndef HSLAM_FRONTEND_FASTSLAM_RUNNER_H_
#define HSLAM_FRONTEND_FASTSLAM_RUNNER_H_

#include <atomic>
#include <functional>
#include <vector>

#include "core/log_replay.h"
#include "core/sensor_data.h"
#include "core/status.h"
#include "frontend/fastslam.h"
#include "frontend/laser_odometry.h"

namespace hslam::frontend {

// Whether `log` has what the motion source needs (wheel odometry; IMU readings); else
// InvalidInput saying what is missing.
Status CheckInputs(const LogSource& log, MotionSource motion);

// Replays `log` through a FrontEnd into `filter` (the inputs each motion source needs: see
// FrontEnd), as `controls` say. Fails (nothing processed) when the log lacks what the
// motion source needs. `track_stats` gets the laser odometry's.
Status RunFastSlam(const LogSource& log, const LaserOdometryOptions& laser_odometry,
                   FastSlam* filter, const RunControls& controls = {},
                   LaserOdometryStats* track_stats = nullptr);
inline Status RunFastSlam(const SensorLog& log, const LaserOdometryOptions& laser_odometry,
                          FastSlam* filter, const RunControls& controls = {},
                          LaserOdometryStats* track_stats = nullptr) {
  return RunFastSlam(LoadedLogSource(log), laser_odometry, filter, controls, track_stats);
}

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_FASTSLAM_RUNNER_H_
