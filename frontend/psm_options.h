#ifndef HSLAM_FRONTEND_PSM_OPTIONS_H_
#define HSLAM_FRONTEND_PSM_OPTIONS_H_

#include <string>

namespace hslam::frontend {

// Parameters of Polar Scan Matching (Diosi & Kleeman, IJRR 2007). Defaults suit indoor
// lasers with 0.25..1 degree resolution; the sensor geometry itself (beams, field of
// view) comes from the scans.
struct PsmOptions {
  // Readings beyond this are not used (metres); also capped by the scan's own max range.
  double max_range_m = 30.0;
  // Readings closer than this are not used (robot body, dust).
  double min_range_m = 0.1;
  // Median filter window on the ranges (odd; 1 disables). Removes mixed pixels (§3.1).
  int median_window = 5;
  // Segmentation: a point starts a new segment when both its range jump from the
  // previous point and its linear-extrapolation error exceed this (metres, §3.1).
  double segment_break_m = 0.2;
  // Lasers finer than dense_increment_rad get each point's surface normal (which the
  // point-to-line refinement, the information and the corridor test lean on) from the line
  // fitted to its segment's points within about normal_span_m around it (at most 10 on
  // each side): from the two neighbours alone their normals are noise (a URG-04LX's beams
  // lie 7 mm apart at 1.1 m, its ranges 1 cm noisy), and their corridors never showed as
  // such. Coarser lasers keep the two neighbours, which the rest of these defaults were
  // tuned with (fitted over 10 cm, the LMS200's corridor loop went from 0.05 to 0.11 m).
  double dense_increment_rad = 0.4 * 3.14159265358979 / 180.0;
  double normal_span_m = 0.1;
  // Orientation search of the first orientation step: +- this (radians). Later steps
  // search +- fine_search_window_rad around the current estimate.
  double search_window_rad = 20.0 * 3.14159265358979 / 180.0;
  double fine_search_window_rad = 3.0 * 3.14159265358979 / 180.0;
  // Range residuals above this are not associated (metres); reduced to
  // final_max_error_m after reduce_after_iterations iterations.
  double max_error_m = 1.0;
  double final_max_error_m = 0.3;
  // The weighting constant C of w = C / (dr^2 + C) in the translation step (m^2), and
  // the smaller value it takes after reduce_after_iterations iterations (§3.3).
  double weight_c_m2 = 0.7 * 0.7;
  double final_weight_c_m2 = 0.1 * 0.1;
  int reduce_after_iterations = 10;
  // Iteration limit and convergence test of the PSM iterations: the pose changed less
  // than these for converged_steps consecutive iterations. The refinement below uses the
  // same thresholds for its last step. Ten PSM iterations suffice before the refinement:
  // on the radish logs 30 gave the same local accuracy at 1.5-2x the time.
  int max_iterations = 10;
  double converged_translation_m = 0.002;
  double converged_rotation_rad = 0.001;
  int converged_steps = 3;
  // Gauss-Newton steps on the point-to-line form of the polar association after the PSM
  // iterations (0 = plain PSM); they remove PSM's bias on oblique surfaces.
  int refine_iterations = 8;
  // A match needs at least this many associated bearings, and this share of the
  // current scan's valid points associated, to be trusted.
  int min_associated = 30;
  double min_associated_fraction = 0.25;
  // The range noise floor used for the covariance (metres): residuals below it do not
  // make the match look more certain than the sensor.
  double range_sigma_floor_m = 0.01;
  // Corridor: the weakest translation direction carries less than this fraction of the
  // strongest one's information.
  double corridor_information_ratio = 0.05;

  // True when the options are usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_PSM_OPTIONS_H_
