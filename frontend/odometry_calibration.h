#ifndef HSLAM_FRONTEND_ODOMETRY_CALIBRATION_H_
#define HSLAM_FRONTEND_ODOMETRY_CALIBRATION_H_

#include <string>

#include "core/pose2.h"

namespace hslam::frontend {

// Online calibration of wheel odometry against laser motion. Wheel encoders err
// systematically (a wheel's radius off by a few per cent, a wrong wheel base): the robot's
// odometry then turns by a fixed amount per metre and counts metres a few per cent long.
// Where the scan matcher sees the motion well these biases are measured; where it is blind
// (a featureless corridor's long axis) the prediction leans on odometry, and uncorrected
// there the bias becomes map error. The model per odometry increment of forward distance d
// and turn dtheta:
//   d' = s * d,   dtheta' = k * dtheta + c * d,
// s, k, c fitted by least squares with exponential forgetting over the path travelled, and
// a prior at the identity (s = k = 1, c = 0) so that a few samples cannot move them far.
struct OdometryCalibrationOptions {
  bool enabled = true;
  // Samples weigh exp(-path since / forgetting_m): the calibration follows slow changes
  // (load, floor) and forgets over about this much path (metres).
  double forgetting_m = 100.0;
  // Weight of the identity prior: as much as samples whose squared forward distances add
  // up to prior_path_m2 (for s and c; 2 samples of 0.5 m make 0.5 m^2) and whose squared
  // turns add up to prior_turn_rad2 (for k; straight runs say nothing about it).
  double prior_path_m2 = 0.5;
  double prior_turn_rad2 = 0.1;
  // Estimates are clamped to these bounds around the identity (beyond them the odometry
  // is broken, not biased).
  double max_scale_error = 0.2;     // |s - 1|, |k - 1|
  double max_turn_per_metre = 0.5;  // |c| (rad/m)
  // A sample that no calibration within those bounds explains to within this (metres,
  // radians) is a slip or a wrong match, not a measurement of the bias.
  double outlier_m = 0.1;
  double outlier_rad = 0.1;
  // An odometry increment longer than this between two scans (metres) is a jump (a logging
  // glitch, a relocalised base), not wheel travel: it passes uncorrected, lest its length
  // times turn_per_metre become a heading jump.
  double max_increment_m = 1.0;

  bool IsValid(std::string* why) const;
};

class OdometryCalibration {
 public:
  // The options must be valid; invalid options abort.
  explicit OdometryCalibration(const OdometryCalibrationOptions& options = {});

  // The calibrated odometry pose for the next raw odometry pose (calibrated increments
  // accumulated from the first raw pose, which is returned as is). Disabled: `raw`.
  Pose2 Correct(const Pose2& raw);

  // Adds a sample: over one interval, the raw odometry moved by `raw_motion` (in the
  // frame of its start) and the laser saw `laser_motion`. `translation_observable` false
  // (a corridor) uses the sample for the turn only. Returns false when it was rejected as
  // an outlier (or nothing moved).
  bool Observe(const Pose2& raw_motion, const Pose2& laser_motion, bool translation_observable);

  double scale() const { return scale_; }
  double turn_gain() const { return turn_gain_; }
  double turn_per_metre() const { return turn_per_metre_; }
  int samples() const { return samples_; }
  int outliers() const { return outliers_; }

  // The calibrated increment for a raw one.
  Pose2 Apply(const Pose2& raw_motion) const;

 private:
  void Solve();

  OdometryCalibrationOptions options_;
  bool started_ = false;
  Pose2 last_raw_;
  Pose2 last_calibrated_;
  // Forgetting-weighted normal equations: translation sum(d_l d_o), sum(d_o^2); turn
  // [sum th_o^2, sum th_o d_o; ., sum d_o^2] and [sum th_l th_o, sum th_l d_o].
  double t_lo_ = 0.0, t_oo_ = 0.0;
  double r_aa_ = 0.0, r_ab_ = 0.0, r_bb_ = 0.0, r_la_ = 0.0, r_lb_ = 0.0;
  double scale_ = 1.0;
  double turn_gain_ = 1.0;
  double turn_per_metre_ = 0.0;
  int samples_ = 0;
  int outliers_ = 0;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_ODOMETRY_CALIBRATION_H_
