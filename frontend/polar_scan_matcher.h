#ifndef HSLAM_FRONTEND_POLAR_SCAN_MATCHER_H_
#define HSLAM_FRONTEND_POLAR_SCAN_MATCHER_H_

#include <Eigen/Core>
#include <vector>

#include "core/pose2.h"
#include "frontend/polar_scan.h"
#include "frontend/psm_options.h"

namespace hslam::frontend {

enum class PsmStatus {
  kConverged,       // the pose settled within the iteration limit
  kNotConverged,    // iteration limit reached; the pose is the last estimate
  kTooFewPoints,    // too few usable or associated points; the pose is the guess
  kDegenerate,      // the least-squares system carries no information; pose is the guess
  kMismatchedScans  // the two scans do not share a beam geometry; pose is the guess
};
const char* ToString(PsmStatus status);

struct PsmResult {
  PsmStatus status = PsmStatus::kTooFewPoints;
  // The current robot pose in the reference robot frame (T_ref_cur).
  Pose2 T_ref_cur;
  // Information matrix of (x, y, yaw) of T_ref_cur: the point-to-line Gauss-Newton system
  // at the solution, scaled by the inverse of the residual variance (never below the
  // range-noise floor), so a poor fit is less certain. Zero when the status is a failure.
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  // e_psm: mean |reference range - projected current range| over associated bearings (m).
  double error_m = 0.0;
  int associated = 0;
  int iterations = 0;
  // A corridor: one translation direction is (nearly) unobservable. The direction, in the
  // reference robot frame, is the along-corridor axis, in (-pi/2, pi/2].
  bool corridor = false;
  double corridor_direction_rad = 0.0;

  // The pose can be trusted as a measurement.
  bool ok() const { return status == PsmStatus::kConverged; }
};

// Polar Scan Matching: Diosi & Kleeman, "Fast laser scan matching using polar
// coordinates", IJRR 26(10), 2007. Projects the current scan into the reference frame in
// polar coordinates and alternates an orientation search over bearing shifts (§3.2) with a
// weighted least-squares translation step on range residuals (§3.3). Both scans must come
// from the same laser (same bearings, same mounting).
//
// Not thread-safe: it keeps scratch buffers between calls so that matching allocates
// nothing. Use one matcher per thread.
class PolarScanMatcher {
 public:
  // The options must be valid (PsmOptions::IsValid); invalid options abort.
  explicit PolarScanMatcher(const PsmOptions& options = {});
  PolarScanMatcher(const PolarScanMatcher&) = delete;
  PolarScanMatcher& operator=(const PolarScanMatcher&) = delete;

  const PsmOptions& options() const { return options_; }

  // Prepares a scan for matching with this matcher's options.
  void Prepare(const LaserScan& scan, PolarScan* out) const {
    PreparePolarScan(scan, options_, out);
  }

  // Matches `current` against `reference` starting from the guess T_ref_cur (robot
  // frames). Never throws; failures are a status with the guess as pose.
  PsmResult Match(const PolarScan& reference, const PolarScan& current, const Pose2& guess);

  // How well `current` fits `reference` at the pose T_ref_cur (robot frames), by the
  // orientation search's criterion (§3.2): the mean |reference range - projected current
  // range| over the bearings both scans cover, each term capped at final_max_error_m.
  // Unlike e_psm, which averages only the associated bearings, it compares any two poses:
  // a pose that associates fewer bearings pays the cap for the others. Returns the cap
  // when the scans share no bearing or do not share a beam geometry.
  double FitError(const PolarScan& reference, const PolarScan& current, const Pose2& T_ref_cur);

 private:
  void UpdateBearingTables(const PolarScan& scan);
  // Projects `current` into the reference laser frame at pose T (§3.1): fills projected_
  // with interpolated ranges at the reference bearings, nearest surface kept.
  void Project(const PolarScan& current, const Pose2& T_lref_lcur);
  // Bearing shift minimising the mean absolute range difference, with parabolic
  // refinement (§3.2). Returns the rotation to apply (radians), or 0 if undetermined.
  double OrientationStep(const PolarScan& reference, int window, double max_error) const;
  // Weighted least-squares translation step (§3.3); false when degenerate.
  bool TranslationStep(const PolarScan& reference, double max_error, double weight_c,
                       Eigen::Vector2d* delta) const;
  struct LineSystem {
    Eigen::Matrix3d JtWJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d JtWe = Eigen::Vector3d::Zero();
    double sum_w = 0.0;
    double sum_w_e2 = 0.0;
    double sum_abs_m = 0.0;  // of the associated range residuals
    int associated = 0;      // bearings with a range residual below max_error
    int rows = 0;            // of those, the ones with a usable surface normal
  };
  LineSystem AccumulateLineSystem(const PolarScan& reference, const Pose2& T_lref_lcur,
                                  double max_error, double weight_c) const;
  void Finish(const PolarScan& reference, const Pose2& T_lref_lcur, double max_error,
              double weight_c, PsmResult* result) const;

  // Projected current range per reference bearing (inf: none).
  const float* projected() const { return padded_projected_.data() + kPadding; }

  // Bearings of padding on either side of the padded buffers: the orientation search reads
  // shifted bearings (up to its largest window plus one block of shifts) without bounds tests.
  static constexpr int kPadding = 264;

  const PsmOptions options_;
  std::vector<float> cos_;
  std::vector<float> sin_;
  double table_angle_min_ = 0.0;
  double table_increment_ = 0.0;
  std::vector<float> padded_projected_;  // projected(), with kPadding of inf either side
  std::vector<float> padded_reference_;  // per Match: reference range if usable, else NaN
  std::vector<float> projected_u_;       // per current point: fractional reference bearing
  std::vector<float> projected_r_;       // per current point: range from the reference origin
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_POLAR_SCAN_MATCHER_H_
