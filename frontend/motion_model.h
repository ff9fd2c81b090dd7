#ifndef HSLAM_FRONTEND_MOTION_MODEL_H_
#define HSLAM_FRONTEND_MOTION_MODEL_H_

#include <random>
#include <string>

#include "core/pose2.h"

// Probabilistic motion models of Thrun, Burgard & Fox, "Probabilistic Robotics", MIT
// Press 2005: the odometry model (§5.4, Tables 5.5 and 5.6) and the velocity model (§5.3,
// Table 5.3). The second paper ("generic SLAM with IMU and laser, no kinematic model")
// feeds them as its OM mode (PSM relative poses) and VM mode (IMU velocities).
//
// The random generator is always the caller's: the particle filter seeds one per particle
// (or per thread slot), so results do not depend on call order across particles or on the
// thread count. Sampling allocates nothing.

namespace hslam::frontend {

struct OdometryMotionModelOptions {
  // alpha1: rotation noise from rotation (variance per rad^2 of turn; 0.01 = 10 % sigma).
  double alpha1 = 0.01;
  // alpha2: rotation noise from translation (rad^2 per m^2; 0.0025 = 0.05 rad per metre).
  double alpha2 = 0.0025;
  // alpha3: translation noise from translation (per m^2 of travel; 0.01 = 10 % sigma).
  double alpha3 = 0.01;
  // alpha4: translation noise from rotation (m^2 per rad^2; 1e-4 = 1 cm per radian).
  double alpha4 = 1e-4;
  // Motions shorter than this (metres) have no meaningful direction: delta_rot1 = 0, the
  // whole turn goes to delta_rot2 and only the forward component is kept as delta_trans.
  double min_translation_m = 1e-4;

  // True when the options are usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

// A relative motion as rotate (rot1), drive straight (trans), rotate (rot2). Backward
// motion keeps |rot1| <= pi/2 with a negative trans, so driving in reverse is not seen as
// two half turns (which would make the rotation noise explode).
struct OdometryDeltas {
  double rot1_rad = 0.0;
  double trans_m = 0.0;
  double rot2_rad = 0.0;
};

// The odometry motion model: noise on the (rot1, trans, rot2) decomposition of the motion
// measured by wheel odometry or by a scan matcher.
class OdometryMotionModel {
 public:
  // The options must be valid (OdometryMotionModelOptions::IsValid); invalid options abort.
  explicit OdometryMotionModel(const OdometryMotionModelOptions& options = {});

  const OdometryMotionModelOptions& options() const { return options_; }

  // The decomposition of a motion given in the robot frame at its start.
  OdometryDeltas Decompose(const Pose2& relative_motion) const;

  // sample_motion_model_odometry (Table 5.6): a pose drawn for a robot at `pose` that
  // odometry saw move from odom_from to odom_to (odometry frame).
  Pose2 Sample(const Pose2& pose, const Pose2& odom_from, const Pose2& odom_to,
               std::mt19937_64& rng) const;
  // The same with the motion already in the robot frame, as PSM gives it (OM mode).
  Pose2 SampleRelative(const Pose2& pose, const Pose2& relative_motion, std::mt19937_64& rng) const;

  // motion_model_odometry (Table 5.5) in log space: log p(to | from, odometry) as the
  // product of three Gaussian densities of the delta errors. The variances come from the
  // odometry's deltas, as in Sample (the book takes them from the hypothesis), so the
  // maximum is at the odometry motion. Variances are floored so zero noise stays finite.
  double LogLikelihood(const Pose2& from, const Pose2& to, const Pose2& odom_from,
                       const Pose2& odom_to) const;

 private:
  const OdometryMotionModelOptions options_;
};

struct VelocityMotionModelOptions {
  // alpha1: translational-velocity noise from v (per (m/s)^2; 0.01 = 10 % sigma).
  double alpha1 = 0.01;
  // alpha2: translational-velocity noise from w ((m/s)^2 per (rad/s)^2).
  double alpha2 = 0.0025;
  // alpha3: rotational-velocity noise from v ((rad/s)^2 per (m/s)^2).
  double alpha3 = 0.0025;
  // alpha4: rotational-velocity noise from w (per (rad/s)^2; 0.01 = 10 % sigma).
  double alpha4 = 0.01;
  // alpha5: final-rotation (gamma) noise from v ((rad/s)^2 per (m/s)^2).
  double alpha5 = 0.001;
  // alpha6: final-rotation (gamma) noise from w (per (rad/s)^2).
  double alpha6 = 0.001;

  // True when the options are usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

// The velocity motion model: the robot drives on a circular arc at constant noisy (v, w)
// for dt, then turns by a noisy extra rotation gamma * dt.
class VelocityMotionModel {
 public:
  // The options must be valid (VelocityMotionModelOptions::IsValid); invalid options abort.
  explicit VelocityMotionModel(const VelocityMotionModelOptions& options = {});

  const VelocityMotionModelOptions& options() const { return options_; }

  // sample_motion_model_velocity (Table 5.3). dt_s <= 0 (or not finite) returns `pose`
  // unchanged; |w| * dt near zero drives a straight line.
  Pose2 Sample(const Pose2& pose, double v_mps, double w_radps, double dt_s,
               std::mt19937_64& rng) const;

 private:
  const VelocityMotionModelOptions options_;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_MOTION_MODEL_H_
