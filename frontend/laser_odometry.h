#ifndef HSLAM_FRONTEND_LASER_ODOMETRY_H_
#define HSLAM_FRONTEND_LASER_ODOMETRY_H_

#include <atomic>
#include <functional>
#include <optional>
#include <vector>

#include "core/log_replay.h"
#include "core/pose2.h"
#include "core/sensor_data.h"
#include "core/trajectory_io.h"
#include "frontend/odometry_calibration.h"
#include "frontend/polar_scan_matcher.h"

namespace hslam::frontend {

struct LaserOdometryOptions {
  PsmOptions psm;
  // Seed each match with wheel odometry when the caller gives it; otherwise (or when
  // false) with a constant-velocity guess from the last two estimates.
  bool use_odometry = true;
  // The reference scan is replaced once the current scan is this far from it (metres,
  // radians), or when fewer than this share of its points associate: matching against a
  // kept reference instead of the previous scan stops per-scan errors from adding up.
  double reference_distance_m = 0.5;
  double reference_angle_rad = 0.35;
  double reference_min_overlap = 0.6;
  // Uncertainty of the wheel-odometry guess, used to fill in what the match cannot see:
  // sigma = odometry_sigma_m + odometry_sigma_per_metre * distance (the constant-velocity
  // guess counts as a few times less certain).
  double odometry_sigma_m = 0.01;
  double odometry_sigma_per_metre = 0.1;
  // ... and of its heading: sigma = rad + rad_per_metre * distance + rad_per_rad * |turn|.
  double odometry_sigma_rad = 0.02;
  double odometry_sigma_rad_per_metre = 0.1;
  double odometry_sigma_rad_per_rad = 0.1;
  // Along a corridor's axis (PsmResult::corridor) a match seeded by wheel odometry keeps
  // none of its information, so the odometry decides there: PSM's few constraints along a
  // corridor (a door at the edge of the range) claim millimetres and are off by
  // decimetres, and which match becomes the next reference favours those that overshoot.
  // On the simulated corridor loop the track ran 10 % fast over 4 m of one corridor. The
  // constant-velocity guess and an integrated IMU measure nothing there: only wheels.
  bool odometry_along_corridors = true;
  // Matches further than this squared Mahalanobis distance from the guess are aliases
  // and rejected. Generous (20 sigma along one axis): real odometry errors are far from
  // Gaussian, and a tighter gate on the radish logs rejects good matches (fr079: 68
  // rejected at 10 sigma, local error 0.039 m instead of 0.032 m).
  double gate_chi2 = 400.0;
  // A match that did not converge (PsmStatus::kNotConverged) stopped while still moving:
  // it is no minimum of the matching cost, so its information is no covariance and the
  // gate above, which trusts that information, does not apply to it. Beyond this squared
  // Mahalanobis distance from the guess (chi-square, 3 dof, 99 %) it is kept only if it
  // fits the scan clearly better than the guess it started from: its FitError below
  // unconverged_fit_ratio times the guess's. Otherwise it is rejected like a gated match
  // (fr079 at 2109.7 s: a person steps in front of the stopping robot and PSM slides
  // 0.6 m away to a pose that fits no better than the odometry). A gate at or above
  // gate_chi2 turns the check off.
  double unconverged_gate_chi2 = 11.34;
  double unconverged_fit_ratio = 0.5;
  // Odometry whose position differs from the constant-velocity extrapolation by more
  // than odometry_glitch_m, while their headings agree within odometry_glitch_rad, is
  // suspect (a translation jump): the scan is also matched from the extrapolation and
  // the better-fitting match is kept.
  double odometry_glitch_m = 0.25;
  double odometry_glitch_rad = 0.25;
  // ... and its match replaces the odometry-seeded one only if that failed or if its
  // e_psm is below this share of the odometry-seeded match's.
  double odometry_overrule_ratio = 0.5;
  // The check runs only when the previous scan is at most this old (seconds).
  double odometry_glitch_max_gap_s = 0.5;
  // Caps of the constant-velocity extrapolation.
  double max_speed_mps = 2.0;
  double max_yaw_rate_radps = 3.0;
  // Online calibration of the wheel odometry against the matches (its scale and turn bias),
  // applied to the odometry before it seeds or fills in a match.
  OdometryCalibrationOptions calibration;
  bool IsValid(std::string* why) const;
};

// Per-scan statistics of the laser odometry.
struct LaserOdometryStats {
  int scans = 0;
  int matched = 0;  // scans whose match converged
  int failed = 0;   // scans placed without a match, by dead reckoning
  int gated = 0;    // of those, matches rejected as too far from the guess (or, unconverged,
                    // as fitting no better than it)
  int reference_updates = 0;
  int odometry_overruled = 0;  // scans placed by the constant-velocity match instead
  int corridor_scans = 0;
  // The odometry calibration: samples used and rejected, and its final estimate.
  int calibration_samples = 0;
  int calibration_outliers = 0;
  double odometry_scale = 1.0;
  double odometry_turn_gain = 1.0;
  double odometry_turn_per_metre = 0.0;
};

// Laser odometry by chained Polar Scan Matching: each scan is matched against a reference
// scan (a recent one, kept while it overlaps enough), seeded by wheel odometry or a
// constant-velocity guess. A failed match places the scan by dead reckoning from the last
// pose and makes it the new reference, so tracking goes on.
class LaserOdometry {
 public:
  explicit LaserOdometry(const LaserOdometryOptions& options = {});

  // The robot pose at `scan`, in the frame of the first scan's pose (the first odometry
  // pose if given, else the identity). `odometry` is the wheel-odometry pose at the
  // scan's time, if known.
  Pose2 Process(const LaserScan& scan, const std::optional<Pose2>& odometry);

  // The last match (against the current reference).
  const PsmResult& last_match() const { return last_match_; }
  // The calibrated odometry pose of the last scan (nullopt without odometry): what a
  // consumer of the same odometry (the particle filter's prediction) should use.
  const std::optional<Pose2>& last_odometry() const { return last_odometry_; }
  const LaserOdometryStats& stats() const { return stats_; }

 private:
  Eigen::Matrix3d GuessInformation(const Pose2& guess, bool from_odometry) const;
  // The pose at time_s extrapolated from the last two at constant velocity (speeds
  // capped); nullopt before two poses.
  std::optional<Pose2> ConstantVelocityPose(double time_s) const;

  const LaserOdometryOptions options_;
  PolarScanMatcher matcher_;
  PolarScan reference_;
  PolarScan current_;
  bool has_reference_ = false;
  Pose2 reference_pose_;
  std::optional<Pose2> reference_odometry_;      // calibrated
  std::optional<Pose2> reference_raw_odometry_;  // as given
  std::optional<Pose2> last_odometry_;           // calibrated, of the last scan
  OdometryCalibration calibration_;
  Pose2 last_pose_;
  Pose2 previous_pose_;
  double last_time_s_ = 0.0;
  double previous_time_s_ = 0.0;
  int poses_seen_ = 0;
  PsmResult last_match_;
  LaserOdometryStats stats_;
};

// Laser odometry over every front-laser scan of `log`, seeded by the odometry each scan
// carries (or by ODOM) when options.use_odometry, as `controls` say: one pose per scan, at
// its time. Fills `stats`.
// A reader's error ends the run with it (*trajectory then holds the scans so far).
Status RunLaserOdometry(const LogSource& log, const LaserOdometryOptions& options,
                        LaserOdometryStats* stats, const RunControls& controls,
                        Trajectory* trajectory);
inline Trajectory RunLaserOdometry(const SensorLog& log, const LaserOdometryOptions& options,
                                   LaserOdometryStats* stats, const RunControls& controls = {}) {
  Trajectory trajectory;
  RunLaserOdometry(LoadedLogSource(log), options, stats, controls, &trajectory);
  return trajectory;
}

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_LASER_ODOMETRY_H_
