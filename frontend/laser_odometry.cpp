#include "frontend/laser_odometry.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/log_replay.h"
#include "core/odometry_interpolation.h"
#include "core/resource_usage.h"
#include "frontend/motion_fusion.h"

namespace hslam::frontend {

bool LaserOdometryOptions::IsValid(std::string* why) const {
  if (!psm.IsValid(why)) return false;
  if (!(reference_distance_m > 0.0) || !(reference_angle_rad > 0.0)) {
    if (why) *why = "laser odometry: reference distance and angle must be positive";
    return false;
  }
  if (!(reference_min_overlap >= 0.0 && reference_min_overlap <= 1.0)) {
    if (why) *why = "laser odometry: reference_min_overlap must be in [0, 1]";
    return false;
  }
  if (!(odometry_sigma_m > 0.0) || !(odometry_sigma_per_metre >= 0.0) ||
      !(odometry_sigma_rad > 0.0) || !(odometry_sigma_rad_per_metre >= 0.0) ||
      !(odometry_sigma_rad_per_rad >= 0.0)) {
    if (why) *why = "laser odometry: odometry sigmas must be positive";
    return false;
  }
  if (!(odometry_glitch_m > 0.0) || !(odometry_glitch_rad > 0.0)) {
    if (why) *why = "laser odometry: odometry glitch thresholds must be positive";
    return false;
  }
  if (!(gate_chi2 > 0.0) || !(max_speed_mps > 0.0) || !(max_yaw_rate_radps > 0.0)) {
    if (why) *why = "laser odometry: gate and speed caps must be positive";
    return false;
  }
  if (!(unconverged_gate_chi2 >= 0.0) || !(unconverged_fit_ratio > 0.0)) {
    if (why) *why = "laser odometry: unconverged gate must be >= 0 and fit ratio positive";
    return false;
  }
  return calibration.IsValid(why);
}

Eigen::Matrix3d LaserOdometry::GuessInformation(const Pose2& guess, bool from_odometry) const {
  // The constant-velocity guess counts as a few times less certain than wheel odometry.
  const double scale = from_odometry ? 1.0 : 3.0;
  return MotionGuessInformation(
      guess, scale * options_.odometry_sigma_m, scale * options_.odometry_sigma_per_metre,
      scale * options_.odometry_sigma_rad, scale * options_.odometry_sigma_rad_per_metre,
      scale * options_.odometry_sigma_rad_per_rad);
}

LaserOdometry::LaserOdometry(const LaserOdometryOptions& options)
    : options_(options), matcher_(options.psm), calibration_(options.calibration) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "LaserOdometry: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

std::optional<Pose2> LaserOdometry::ConstantVelocityPose(double time_s) const {
  if (poses_seen_ < 2 || !(last_time_s_ > previous_time_s_)) return std::nullopt;
  const Pose2 velocity_step = Between(previous_pose_, last_pose_);
  const double ratio = (time_s - last_time_s_) / (last_time_s_ - previous_time_s_);
  const double r = std::clamp(ratio, 0.0, 3.0);
  const double dt = std::max(time_s - last_time_s_, 1e-3);
  // A diverged estimate must not feed itself: cap the extrapolated speeds.
  const double speed_scale =
      std::min(1.0, options_.max_speed_mps * dt / std::max(r * velocity_step.Norm(), 1e-9));
  const double turn_scale = std::min(
      1.0, options_.max_yaw_rate_radps * dt / std::max(r * std::abs(velocity_step.yaw), 1e-9));
  return last_pose_ * Pose2(r * speed_scale * velocity_step.x, r * speed_scale * velocity_step.y,
                            r * turn_scale * velocity_step.yaw);
}

Pose2 LaserOdometry::Process(const LaserScan& scan, const std::optional<Pose2>& odometry) {
  ++stats_.scans;
  const std::optional<Pose2> raw = options_.use_odometry ? odometry : std::nullopt;
  const std::optional<Pose2> odom =
      raw ? std::optional<Pose2>(calibration_.Correct(*raw)) : std::nullopt;
  if (!has_reference_) {
    matcher_.Prepare(scan, &reference_);
    has_reference_ = true;
    reference_pose_ = odom.value_or(Pose2());
    reference_odometry_ = last_odometry_ = odom;
    reference_raw_odometry_ = raw;
    last_pose_ = previous_pose_ = reference_pose_;
    last_time_s_ = previous_time_s_ = scan.time_s;
    poses_seen_ = 1;
    ++stats_.matched;
    return reference_pose_;
  }

  // The guess: odometry's motion since the reference, else constant velocity.
  const std::optional<Pose2> extrapolated = ConstantVelocityPose(scan.time_s);
  Pose2 predicted;
  bool from_odometry = false;
  if (odom && reference_odometry_) {
    predicted = reference_pose_ * Between(*reference_odometry_, *odom);
    from_odometry = true;
  } else {
    predicted = extrapolated.value_or(last_pose_);
  }
  Pose2 guess = Between(reference_pose_, predicted);

  matcher_.Prepare(scan, &current_);
  last_match_ = matcher_.Match(reference_, current_, guess);
  // Wheel odometry jumps (slip, a bumped caster, logging glitches: fr079 has metre-sized
  // ones): when it disagrees with the constant-velocity extrapolation, match from that too
  // and keep the better fit; the scan is then placed without odometry.
  // Only over short gaps: after a logging gap the extrapolation means nothing (aces has a
  // 3 s gap in the middle of a turn).
  if (from_odometry && extrapolated &&
      scan.time_s - last_time_s_ <= options_.odometry_glitch_max_gap_s) {
    const Pose2 disagreement = Between(predicted, *extrapolated);
    // Wheel odometry's heading rarely jumps; a large heading disagreement more likely
    // means the extrapolation is wrong (a turn starting), so it never overrules.
    if (disagreement.Norm() > options_.odometry_glitch_m &&
        std::abs(disagreement.yaw) <= options_.odometry_glitch_rad) {
      const Pose2 alternative_guess = Between(reference_pose_, *extrapolated);
      const PsmResult alternative = matcher_.Match(reference_, current_, alternative_guess);
      // A converged odometry-seeded match is overruled only by a clearly better fit: in a
      // symmetric room a wrong match can fit about as well as the right one. (Treating an
      // unconverged one the same loses most of fr079's odometry jumps: its frontend
      // relation error grows from 0.036 to 0.70 m.)
      if (alternative.ok() &&
          (!last_match_.ok() ||
           alternative.error_m < options_.odometry_overrule_ratio * last_match_.error_m)) {
        last_match_ = alternative;
        predicted = *extrapolated;
        guess = alternative_guess;
        from_odometry = false;
        ++stats_.odometry_overruled;
      }
    }
  }
  Pose2 pose;
  bool replace_reference = false;
  const bool usable = last_match_.ok() || last_match_.status == PsmStatus::kNotConverged;
  bool gated = false;
  // Gates the match, and where the match is blind (a corridor's long axis) decides.
  const Eigen::Matrix3d guess_information = GuessInformation(guess, from_odometry);
  if (usable) {
    // A match far outside the guess's uncertainty is an alias (periodic doors, pilasters),
    // not a measurement: gate it by its Mahalanobis distance from the guess.
    const Eigen::Vector3d innovation(last_match_.T_ref_cur.x - guess.x,
                                     last_match_.T_ref_cur.y - guess.y,
                                     WrapAngle(last_match_.T_ref_cur.yaw - guess.yaw));
    const double distance2 = innovation.dot(guess_information * innovation);
    gated = distance2 > options_.gate_chi2;
    // An unconverged match is no minimum, so its information (which the gate and the
    // fusion trust) is not its uncertainty: far from the guess it has to fit the scan
    // clearly better than the guess does.
    if (!gated && last_match_.status == PsmStatus::kNotConverged &&
        distance2 > options_.unconverged_gate_chi2) {
      const double match_fit = matcher_.FitError(reference_, current_, last_match_.T_ref_cur);
      const double guess_fit = matcher_.FitError(reference_, current_, guess);
      gated = !(match_fit < options_.unconverged_fit_ratio * guess_fit);
    }
  }
  if (usable && !gated) {
    Eigen::Matrix3d match_information = last_match_.information;
    if (from_odometry && options_.odometry_along_corridors && last_match_.corridor) {
      // Project the corridor's axis out of the match's information.
      const Eigen::Vector2d along(std::cos(last_match_.corridor_direction_rad),
                                  std::sin(last_match_.corridor_direction_rad));
      Eigen::Matrix3d projection = Eigen::Matrix3d::Identity();
      projection.topLeftCorner<2, 2>() -= along * along.transpose();
      match_information = projection * match_information * projection;
    }
    const Pose2 motion =
        FuseMotions(last_match_.T_ref_cur, match_information, guess, guess_information);
    pose = reference_pose_ * motion;
    const double overlap =
        current_.valid_count > 0 ? double(last_match_.associated) / current_.valid_count : 0.0;
    replace_reference = motion.Norm() > options_.reference_distance_m ||
                        std::abs(motion.yaw) > options_.reference_angle_rad ||
                        overlap < options_.reference_min_overlap;
    ++stats_.matched;
    if (last_match_.corridor) ++stats_.corridor_scans;
  } else {
    ++stats_.failed;
    if (gated) ++stats_.gated;
    // No laser evidence for this scan: dead-reckon from the last pose by the odometry step
    // since the last scan. The odometry motion since the reference (the guess) would put
    // back the odometry error that the matches since the reference took out (fr079 at
    // 1243.5 s: 0.16 rad of heading).
    pose =
        from_odometry && last_odometry_ ? last_pose_ * Between(*last_odometry_, *odom) : predicted;
    replace_reference = true;
  }
  if (replace_reference) {
    // A converged match seeded by the odometry measures the odometry's bias over the
    // reference interval (its long axis not in a corridor).
    if (usable && !gated && last_match_.ok() && from_odometry && raw && reference_raw_odometry_) {
      calibration_.Observe(Between(*reference_raw_odometry_, *raw), last_match_.T_ref_cur,
                           !last_match_.corridor);
      stats_.calibration_samples = calibration_.samples();
      stats_.calibration_outliers = calibration_.outliers();
      stats_.odometry_scale = calibration_.scale();
      stats_.odometry_turn_gain = calibration_.turn_gain();
      stats_.odometry_turn_per_metre = calibration_.turn_per_metre();
    }
    std::swap(reference_, current_);
    reference_pose_ = pose;
    reference_odometry_ = odom;
    reference_raw_odometry_ = raw;
    ++stats_.reference_updates;
  }
  last_odometry_ = odom;
  previous_pose_ = last_pose_;
  previous_time_s_ = last_time_s_;
  last_pose_ = pose;
  last_time_s_ = scan.time_s;
  ++poses_seen_;
  return pose;
}

Status RunLaserOdometry(const LogSource& log, const LaserOdometryOptions& options,
                        LaserOdometryStats* stats, const RunControls& controls,
                        Trajectory* trajectory) {
  // The replay's sink: each scan with the wheel odometry at its time.
  struct Sink {
    LaserOdometry odometry;
    StreamOdometry wheel;
    Trajectory trajectory;
    void AddOdometry(const OdometryReading& reading) { wheel.Add(reading); }
    void AddImu(const ImuReading&) {}
    Status AddScan(const LaserScan& scan) {
      trajectory.push_back({scan.time_s, odometry.Process(scan, wheel.At(scan))});
      return Status::Ok();
    }
  } sink{LaserOdometry(options), {}, {}};
  sink.trajectory.reserve(log.counts().front_scans);
  const Status status = ReplayLog(log, controls, sink);
  *stats = sink.odometry.stats();
  *trajectory = std::move(sink.trajectory);
  return status;
}

}  // namespace hslam::frontend
