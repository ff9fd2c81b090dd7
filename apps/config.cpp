#include "apps/config.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

namespace hslam::apps {
namespace {

// ---- Scalars: strict parsing (the whole text must be the value) and exact printing.

bool ParseDouble(std::string text, double* out) {
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) return false;
  *out = value;
  return true;
}

template <typename Integer>
bool ParseInteger(const std::string& text, Integer* out) {
  Integer value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end) return false;
  *out = value;
  return true;
}

// The shortest text that reads back as the same double, with ".0" on whole numbers so
// the key's type shows.
std::string FormatDouble(double value) {
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  std::string text(buffer, ec == std::errc() ? ptr : buffer);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text;
}

bool ParseFusionMode(const std::string& name, frontend::FusedPredictionMode* out) {
  if (name == "per-direction")
    *out = frontend::FusedPredictionMode::kPerDirection;
  else if (name == "scalar")
    *out = frontend::FusedPredictionMode::kScalar;
  else
    return false;
  return true;
}

const char* FusionModeName(frontend::FusedPredictionMode mode) {
  return mode == frontend::FusedPredictionMode::kScalar ? "scalar" : "per-direction";
}

// ---- The schema: every key, bound to a field of one HslamConfig.

struct Field {
  std::string path;     // dotted: "frontend.particles.count"
  std::string comment;  // one line, written above the key
  std::string expects;  // for errors: "a number", "one of energy|likelihood-field"
  std::function<bool(const std::string&)> set;  // false when the text does not fit
  std::function<std::string()> get;             // the value as YAML text
};

struct Section {
  std::string path;
  std::string comment;
};

class Schema {
 public:
  explicit Schema(HslamConfig* config);

  const std::vector<Field>& fields() const { return fields_; }
  const Field* Find(const std::string& path) const {
    for (const Field& field : fields_)
      if (field.path == path) return &field;
    return nullptr;
  }
  // True when `path` names a section (some key lies below it).
  bool IsSection(const std::string& path) const {
    for (const Field& field : fields_)
      if (field.path.compare(0, path.size() + 1, path + ".") == 0) return true;
    return false;
  }
  const std::string* SectionComment(const std::string& path) const {
    for (const Section& section : sections_)
      if (section.path == path) return &section.comment;
    return nullptr;
  }

 private:
  void Begin(const std::string& name, const std::string& comment) {
    prefix_.push_back(name);
    sections_.push_back({Path(""), comment});
    sections_.back().path.pop_back();  // the trailing '.'
  }
  void End() { prefix_.pop_back(); }
  std::string Path(const std::string& key) const {
    std::string path;
    for (const std::string& part : prefix_) path += part + ".";
    return path + key;
  }

  void Number(const std::string& key, double* value, const std::string& comment) {
    fields_.push_back({Path(key), comment, "a number",
                       [value](const std::string& text) { return ParseDouble(text, value); },
                       [value] { return FormatDouble(*value); }});
  }
  void Integer(const std::string& key, int* value, const std::string& comment) {
    fields_.push_back({Path(key), comment, "an integer",
                       [value](const std::string& text) { return ParseInteger(text, value); },
                       [value] { return std::to_string(*value); }});
  }
  void Unsigned(const std::string& key, std::uint64_t* value, const std::string& comment) {
    fields_.push_back({Path(key), comment, "a non-negative integer",
                       [value](const std::string& text) { return ParseInteger(text, value); },
                       [value] { return std::to_string(*value); }});
  }
  void Boolean(const std::string& key, bool* value, const std::string& comment) {
    fields_.push_back({Path(key), comment, "true or false",
                       [value](const std::string& text) {
                         if (text != "true" && text != "false") return false;
                         *value = text == "true";
                         return true;
                       },
                       [value] { return std::string(*value ? "true" : "false"); }});
  }
  template <typename Enum>
  void Choice(const std::string& key, Enum* value, bool (*parse)(const std::string&, Enum*),
              const char* (*name)(Enum), const std::string& choices, const std::string& comment) {
    fields_.push_back({Path(key), comment, "one of " + choices,
                       [value, parse](const std::string& text) { return parse(text, value); },
                       [value, name] { return std::string(name(*value)); }});
  }

  void AddPsm(frontend::PsmOptions* o);
  void AddLaserOdometry(frontend::LaserOdometryOptions* o);
  void AddFrontend(frontend::FastSlamOptions* o);
  void AddScanToMapMatcher(frontend::ScanToMapMatcherOptions* o);
  void AddDistanceMap(mapping::LocalDistanceMapOptions* o);
  void AddCorrelativeSearch(backend::CorrelativeScanMatcherOptions* o);
  void AddPointLineIcp(backend::PointLineIcpOptions* o);
  void AddBackEnd(backend::HybridSlamOptions* o);
  void PoseGraphKeys(backend::PoseGraphOptions* o);
  void AddGrid(mapping::OccupancyGridOptions* o);
  void AddLocalization(frontend::MonteCarloLocalizationOptions* o);
  void AddReader(CarmenReaderOptions* o);
  void AddOdometryMotionModel(frontend::OdometryMotionModelOptions* o);
  void AddOdometryCalibration(frontend::OdometryCalibrationOptions* c);
  void AddLikelihoodField(mapping::LikelihoodFieldOptions* o);
  void AddLearnedMotionNoise(frontend::LearnedMotionNoiseOptions* o);

  std::vector<std::string> prefix_;
  std::vector<Field> fields_;
  std::vector<Section> sections_;
};

Schema::Schema(HslamConfig* config) {
  Begin("psm", "Polar Scan Matching (Diosi & Kleeman 2007): the scan matcher of psm and frontend.");
  AddPsm(&config->laser_odometry.psm);
  End();
  Begin("laser_odometry", "Laser odometry: chained PSM against a kept reference scan.");
  AddLaserOdometry(&config->laser_odometry);
  End();
  Begin("frontend", "The FastSLAM particle filter of --method frontend (the first paper).");
  AddFrontend(&config->frontend);
  End();
  Begin("backend", "The pose-graph back end of --method hybrid and hslam refine.");
  AddBackEnd(&config->hybrid);
  End();
  Begin("grid", "The occupancy grid of every method (the frontend's grids too).");
  AddGrid(&config->grid);
  End();
  Begin("localization", "Monte Carlo localization in a saved map (hslam localize).");
  AddLocalization(&config->localization);
  End();
  Begin("reader", "The CARMEN log reader.");
  AddReader(&config->reader);
  End();
}

void Schema::AddPsm(frontend::PsmOptions* o) {
  Number("max_range_m", &o->max_range_m,
         "Readings beyond this are not used (metres); also capped by the scan's own max range.");
  Number("min_range_m", &o->min_range_m,
         "Readings closer than this are not used (metres: robot body, dust).");
  Integer("median_window", &o->median_window,
          "Median filter window on the ranges (odd; 1 disables): removes mixed pixels (§3.1).");
  Number("segment_break_m", &o->segment_break_m,
         "A segment breaks where range jump and extrapolation error exceed this (metres).");
  Number("dense_increment_rad", &o->dense_increment_rad,
         "Lasers finer than this (radians) fit each normal over normal_span_m ...");
  Number("normal_span_m", &o->normal_span_m,
         "... of the point's segment (metres); coarser ones use the two neighbours.");
  Number("search_window_rad", &o->search_window_rad,
         "Orientation search of the first orientation step: +- this (radians).");
  Number("fine_search_window_rad", &o->fine_search_window_rad,
         "Orientation search of the later steps, around the current estimate (radians).");
  Number("max_error_m", &o->max_error_m,
         "Range residuals above this are not associated (metres) ...");
  Number("final_max_error_m", &o->final_max_error_m,
         "... and above this after reduce_after_iterations iterations (metres).");
  Number("weight_c_m2", &o->weight_c_m2,
         "The constant C of w = C / (dr^2 + C) in the translation step (m^2, §3.3) ...");
  Number("final_weight_c_m2", &o->final_weight_c_m2,
         "... and its value after reduce_after_iterations iterations (m^2).");
  Integer("reduce_after_iterations", &o->reduce_after_iterations,
          "Iterations after which max_error_m and weight_c_m2 take their final values.");
  Integer("max_iterations", &o->max_iterations, "Iteration limit of the PSM iterations.");
  Number("converged_translation_m", &o->converged_translation_m,
         "Converged: the pose changed less than this (metres) ...");
  Number("converged_rotation_rad", &o->converged_rotation_rad, "... and this (radians) ...");
  Integer("converged_steps", &o->converged_steps,
          "... for this many consecutive iterations (the refinement's last step too).");
  Integer("refine_iterations", &o->refine_iterations,
          "Gauss-Newton point-to-line steps after the PSM iterations (0: plain PSM).");
  Integer("min_associated", &o->min_associated,
          "A match needs at least this many associated bearings to be trusted ...");
  Number("min_associated_fraction", &o->min_associated_fraction,
         "... and this share of the current scan's valid points associated.");
  Number("range_sigma_floor_m", &o->range_sigma_floor_m,
         "Range noise floor of the covariance (metres): smaller residuals add no certainty.");
  Number("corridor_information_ratio", &o->corridor_information_ratio,
         "Corridor: the weakest direction has below this share of the strongest's information.");
}

void Schema::AddLaserOdometry(frontend::LaserOdometryOptions* o) {
  Number("reference_distance_m", &o->reference_distance_m,
         "The reference scan is replaced once the current scan is this far from it (metres) ...");
  Number("reference_angle_rad", &o->reference_angle_rad,
         "... or turned this much from it (radians) ...");
  Number("reference_min_overlap", &o->reference_min_overlap,
         "... or when fewer than this share of its points associate.");
  Number("odometry_sigma_m", &o->odometry_sigma_m,
         "Wheel-odometry guess: sigma_xy = sigma_m + sigma_per_metre * distance (metres) ...");
  Number("odometry_sigma_per_metre", &o->odometry_sigma_per_metre,
         "... growth of sigma_xy per metre (the constant-velocity guess counts 3x less certain).");
  Number("odometry_sigma_rad", &o->odometry_sigma_rad,
         "Its heading: sigma = rad + rad_per_metre * distance + rad_per_rad * |turn| (radians).");
  Number("odometry_sigma_rad_per_metre", &o->odometry_sigma_rad_per_metre,
         "... growth of the heading sigma per metre travelled.");
  Number("odometry_sigma_rad_per_rad", &o->odometry_sigma_rad_per_rad,
         "... growth of the heading sigma per radian turned.");
  Boolean("odometry_along_corridors", &o->odometry_along_corridors,
          "Along a corridor's axis the wheel odometry decides: the match's information there is "
          "dropped.");
  Number("gate_chi2", &o->gate_chi2,
         "Matches further than this squared Mahalanobis distance from the guess are rejected.");
  Number("odometry_glitch_m", &o->odometry_glitch_m,
         "Odometry this far from the constant-velocity extrapolation (metres) is suspect ...");
  Number("odometry_glitch_rad", &o->odometry_glitch_rad,
         "... while the headings agree within this (radians): the scan is also matched from it.");
  Number("odometry_overrule_ratio", &o->odometry_overrule_ratio,
         "That match wins if the odometry-seeded one failed or its e_psm is below this share.");
  Number("unconverged_gate_chi2", &o->unconverged_gate_chi2,
         "An unconverged match farther than this (chi-square) from the guess is kept only ...");
  Number("unconverged_fit_ratio", &o->unconverged_fit_ratio,
         "... when its capped fit error is below this share of the guess's (an occluder).");
  Number("odometry_glitch_max_gap_s", &o->odometry_glitch_max_gap_s,
         "The glitch check runs only when the previous scan is at most this old (seconds).");
  Number("max_speed_mps", &o->max_speed_mps,
         "Speed cap of the constant-velocity extrapolation (m/s).");
  Number("max_yaw_rate_radps", &o->max_yaw_rate_radps,
         "Turn-rate cap of the constant-velocity extrapolation (rad/s).");
  Begin(
      "calibration",
      "Online wheel-odometry calibration against the matches: d' = s d, dtheta' = k dtheta + c d.");
  AddOdometryCalibration(&o->calibration);
  End();
}

void Schema::AddOdometryCalibration(frontend::OdometryCalibrationOptions* c) {
  Boolean("enabled", &c->enabled,
          "Fit s, k, c and correct the odometry before it seeds or fills in a match.");
  Number("forgetting_m", &c->forgetting_m,
         "Samples are forgotten over about this much path (metres) ...");
  Number("prior_path_m2", &c->prior_path_m2,
         "Identity prior on s and c: worth samples whose squared distances sum to this (m^2) ...");
  Number("prior_turn_rad2", &c->prior_turn_rad2,
         "... and on k: samples whose squared turns sum to this (rad^2).");
  Number("max_scale_error", &c->max_scale_error, "|s - 1| and |k - 1| are clamped to this ...");
  Number("max_turn_per_metre", &c->max_turn_per_metre, "... and |c| to this (rad/m).");
  Number("outlier_m", &c->outlier_m,
         "A sample no calibration within the bounds explains to this (metres) is ignored ...");
  Number("outlier_rad", &c->outlier_rad, "... or to this (radians).");
  Number("max_increment_m", &c->max_increment_m,
         "Longer odometry steps between two scans are jumps, passed uncorrected (metres).");
}

void Schema::AddOdometryMotionModel(frontend::OdometryMotionModelOptions* o) {
  Number("alpha1", &o->alpha1, "alpha1: rotation noise from rotation (variance per rad^2).");
  Number("alpha2", &o->alpha2, "alpha2: rotation noise from translation (rad^2 per m^2).");
  Number("alpha3", &o->alpha3, "alpha3: translation noise from translation (per m^2).");
  Number("alpha4", &o->alpha4, "alpha4: translation noise from rotation (m^2 per rad^2).");
  Number("min_translation_m", &o->min_translation_m,
         "Motions shorter than this (metres) have no direction: the whole turn is rot2.");
}

void Schema::AddLearnedMotionNoise(frontend::LearnedMotionNoiseOptions* o) {
  Number("prior_sigma_m", &o->prior_sigma_m,
         "Prior noise: metres per sqrt(metre) of motion (a random walk) ...");
  Number("prior_sigma_rad", &o->prior_sigma_rad, "... and radians per sqrt(metre).");
  Number("turn_metres_per_rad", &o->turn_metres_per_rad,
         "A turn counts as this much path (metres per radian) ...");
  Number("min_metres", &o->min_metres, "... and every step as at least this much (metres).");
  Number("prior_weight", &o->prior_weight, "The prior weighs as this many observations ...");
  Number("horizon", &o->horizon, "... and the learned noise forgets over this many.");
  Number("residual_cap", &o->residual_cap,
         "One residual counts at most this many times the current variance.");
  Number("outlier_chi2", &o->outlier_chi2,
         "A residual beyond this squared Mahalanobis distance (3 dof) is an outlier.");
}

void Schema::AddScanToMapMatcher(frontend::ScanToMapMatcherOptions* o) {
  Integer("max_points", &o->max_points,
          "At most this many end points of a scan are used (evenly spread over the hits).");
  Number("max_range_m", &o->max_range_m,
         "Hits farther than this from the laser are not used (metres) ...");
  Number("range_margin_m", &o->range_margin_m,
         "... nor within this of the scan's max range: those walls outrun the map (metres).");
  Integer("max_iterations", &o->max_iterations, "Gauss-Newton iterations at most ...");
  Number("min_step_m", &o->min_step_m, "... stopping at a step below this (metres) ...");
  Number("min_step_rad", &o->min_step_rad, "... and this (radians).");
  Number("huber_m", &o->huber_m, "Point-to-map distances above this get Huber weights (metres).");
  Number("max_step_m", &o->max_step_m,
         "Longer steps are scaled down to this (metres): the map is a good model only nearby ...");
  Number("max_step_rad", &o->max_step_rad, "... and the same for the rotation (radians).");
  Number("min_incidence_cos", &o->min_incidence_cos,
         "Polar range error = map distance / cos(beam, normal), the cosine floored at this.");
  Number("error_cap_m", &o->error_cap_m,
         "Points whose polar range error exceeds this are not associated (metres).");
  Number("inlier_distance_m", &o->inlier_distance_m,
         "Points nearer to the map than this count as inliers (metres).");
  Number("map_sigma_m", &o->map_sigma_m,
         "Sigma of one point's distance to the map (metres, tempered): map against prior.");
}

void Schema::AddDistanceMap(mapping::LocalDistanceMapOptions* o) {
  Number("half_size_m", &o->half_size_m,
         "Half side of the window (metres): useful laser range plus the largest pose error.");
  Number("occupied_probability", &o->occupied_probability,
         "Cells known with p >= this are obstacles.");
  Number("max_distance_m", &o->max_distance_m,
         "Distances are clipped here (metres): far from walls only the direction matters.");
}

void Schema::AddCorrelativeSearch(backend::CorrelativeScanMatcherOptions* o) {
  Number("linear_window_m", &o->linear_window_m,
         "Translations searched: +- this around the estimate in x and y (metres).");
  Number("angular_window_rad", &o->angular_window_rad,
         "Rotations searched: +- this around the estimate's heading (radians).");
  Number("max_range_m", &o->max_range_m, "Hits farther than this are not used (metres).");
  Integer("max_points", &o->max_points, "At most this many points are scored ...");
  Integer("min_points", &o->min_points, "... and with fewer the match is refused.");
  Integer("branch_and_bound_depth", &o->branch_and_bound_depth,
          "Levels of the branch-and-bound tree (a root covers 2^(depth-1) cells a side).");
  Number("min_score", &o->min_score,
         "Matches scoring below this (mean cell probability, 0..1) are rejected.");
}

void Schema::AddPointLineIcp(backend::PointLineIcpOptions* o) {
  Number("max_range_m", &o->max_range_m, "Hits farther than this are not used (metres).");
  Number("normal_span_m", &o->normal_span_m,
         "A point's normal: fitted to its scan's hits within this of it (metres) ...");
  Number("walls_gap_m", &o->walls.gap_m,
         "... neighbours farther apart than this plus walls_gap_beams x range x beam step ...");
  Number("walls_gap_beams", &o->walls.gap_beams, "... (at most walls_max_gap_m) ...");
  Number("walls_max_gap_m", &o->walls.max_gap_m, "... lie on another surface.");
  Number("max_line_ratio", &o->max_line_ratio,
         "A neighbourhood is a line when its minor scatter is at most this share of the major.");
  Number("hash_cell_m", &o->hash_cell_m, "The reference points are hashed in cells of this size.");
  Number("max_distance_m", &o->max_distance_m,
         "Correspondences: the nearest reference point within this (metres) ...");
  Number("min_distance_m", &o->min_distance_m, "... shrinking to this over the iterations ...");
  Number("max_normal_angle_rad", &o->max_normal_angle_rad,
         "... whose normal is within this of the point's (radians).");
  Number("huber_m", &o->huber_m, "Residuals above this get Huber weights (metres).");
  Integer("max_iterations", &o->max_iterations, "Gauss-Newton iterations at most ...");
  Number("min_step_m", &o->min_step_m, "... stopping below this step (metres) ...");
  Number("min_step_rad", &o->min_step_rad, "... and this (radians).");
  Number("min_sigma_m", &o->min_sigma_m,
         "The residuals' standard deviation is never taken below this (metres).");
}

void Schema::AddBackEnd(backend::HybridSlamOptions* hybrid) {
  backend::BackEndOptions* o = &hybrid->back_end;
  Number("keyframe_distance_m", &o->keyframe_distance_m,
         "A keyframe once the best particle moved this far since the last one (metres) ...");
  Number("keyframe_angle_rad", &o->keyframe_angle_rad, "... or turned this much (radians).");
  Number("sequential_covariance_scale", &o->sequential_covariance_scale,
         "Sequential edge covariance: this * H^-1 of the PSM match of the two keyframes ...");
  Number("sequential_floor_sigma_m", &o->sequential_floor_sigma_m,
         "... plus this sigma squared (metres) ...");
  Number("sequential_floor_sigma_rad", &o->sequential_floor_sigma_rad,
         "... and this (radians) on the diagonal.");
  Number("sequential_sigma_per_m", &o->sequential_sigma_per_m,
         "When PSM fails: sigma_xy = floor + this * distance (metres per metre) ...");
  Number("sequential_sigma_rad_per_m", &o->sequential_sigma_rad_per_m,
         "... and sigma_yaw = floor + this * distance (radians per metre).");
  Number("consistency_window_m", &o->consistency_window_m,
         "A verified closure is added once another found within this much path agrees ...");
  Number("consistency_m", &o->consistency_m,
         "... both placing the newer keyframe within this (metres) ...");
  Number("consistency_per_m", &o->consistency_per_m,
         "... plus this per metre of path between their keyframes ...");
  Number("consistency_rad", &o->consistency_rad, "... and this (radians) of the same pose.");
  Number("lone_min_score", &o->lone_min_score,
         "An unconfirmed closure is still added if it scores at least this ...");
  Number("lone_max_chi2", &o->lone_max_chi2,
         "... and fits the chain of sequential edges between its keyframes (chi-square, 3 dof).");
  Number("optimize_chi2", &o->optimize_chi2,
         "A new loop edge with a chi-square above this at the estimate optimises at once ...");
  Integer("optimize_every_loops", &o->optimize_every_loops,
          "... otherwise the graph is optimised every this many loop edges (and at the end).");
  Number("optimize_spacing", &o->optimize_spacing,
         "Optimisations wait for this share of the graph's keyframes to be added (0: none).");
  Integer("incremental_max_iterations", &o->incremental_max_iterations,
          "Iteration limit of the optimisations during the run (0: graph.max_iterations).");
  Number("reject_chi2", &o->reject_chi2,
         "After optimising, loop edges with a chi-square above this are disabled (3 dof).");
  Choice("sequential_source", &hybrid->sequential_source, &backend::ParseSequentialSource,
         &backend::SequentialSourceName, "filter, track",
         "Sequential edges and in-between scans: the best particle's motion or the laser track.");
  Boolean("feedback", &hybrid->feedback,
          "Move the filter into the corrected frame (and rebuild its map) after optimising ...");
  Number("feedback_min_shift_m", &hybrid->feedback_min_shift_m,
         "... when the newest keyframe moved at least this far (metres) ...");
  Number("feedback_min_shift_rad", &hybrid->feedback_min_shift_rad, "... or turned this much.");
  Number(
      "feedback_map_radius_m", &hybrid->feedback_map_radius_m,
      "The rebuilt filter map holds the keyframes within this of the newest (metres; 0: all) ...");
  Number("feedback_map_cell_m", &hybrid->feedback_map_cell_m,
         "... the newest per cell of this size and heading quadrant (metres; 0: all of them).");
  Boolean("final_keyframe", &hybrid->final_keyframe,
          "The run's last scan becomes a keyframe and is searched for loops (ends at the start).");
  Boolean("scan_alignment", &hybrid->alignment.enabled,
          "At the end, refine each placed scan against the scans just before and after it ...");
  Integer("scan_alignment_window", &hybrid->alignment.window_scans, "... this many on each side.");
  Boolean("local_match", &o->local_match,
          "Sequential edges from matching each keyframe against the submap of those before it.");
  Number("local_window_sigmas", &o->local_window_sigmas,
         "The local match searches this many standard deviations of the guesses' noise.");
  Number("local_decisive_share", &o->local_decisive_share,
         "Between disagreeing sources a match decides when it fits this much better (0..1).");
  Begin("evidence", "The noise of each motion source, learned from the verified local matches.");
  backend::MotionEvidenceOptions* e = &o->evidence;
  AddLearnedMotionNoise(&e->noise);
  Number("outlier_rate_margin", &e->outlier_rate_margin,
         "Between disagreeing sources, one is preferred when its outlier rate is this lower.");
  End();
  Begin("local", "The sequential edges' match against the submap of the keyframes before.");
  backend::LocalScanMatcherOptions* m = &o->local;
  Number("submap_travel_m", &m->submap_travel_m,
         "The submap holds the keyframes within this much path before the new one (metres) ...");
  Integer("max_submap_keyframes", &m->max_submap_keyframes, "... at most this many of them.");
  Number("max_range_m", &m->max_range_m, "Hits farther than this are not used (metres).");
  Number("resolution_m", &m->resolution_m, "Submap cell size (metres).");
  Number("min_window_m", &m->min_window_m,
         "The search covers at least this around the best guess (metres) ...");
  Number("min_window_rad", &m->min_window_rad, "... and this (radians).");
  Number("walls_gap_m", &m->walls.gap_m,
         "Neighbouring hits closer than this plus walls_gap_beams x range x beam step ...");
  Number("walls_gap_beams", &m->walls.gap_beams, "... are joined by a wall in the search grid ...");
  Number("walls_max_gap_m", &m->walls.max_gap_m, "... if at most this far apart (metres).");
  Number("min_fit_share", &m->min_fit_share,
         "Refused: the refined scan fits the submap's walls less well than this (0..1).");
  Number("covariance_scale", &m->covariance_scale,
         "Edge covariance: this * H^-1 of the refinement ...");
  Number("floor_sigma_m", &m->floor_sigma_m, "... plus this sigma squared (metres) ...");
  Number("floor_sigma_rad", &m->floor_sigma_rad, "... and this (radians) on the diagonal.");
  Begin("search", "The correlative search (its window narrowed to the guesses' spread).");
  AddCorrelativeSearch(&m->search);
  End();
  Begin("refinement", "Point-to-line ICP against the submap's walls, the guess as prior.");
  AddPointLineIcp(&m->refinement);
  End();
  End();
  Begin("drift",
        "Loop closure beyond the loop search's reach: the last metres against the old map.");
  backend::DriftLoopSearchOptions* d = &o->drift;
  Boolean("enabled", &d->enabled, "Search for closures at any drift the graph allows.");
  Number("min_reach_m", &d->min_reach_m,
         "Only where the drift bound to old keyframes exceeds this (metres) ...");
  Number("every_m", &d->every_m, "... at most once per this much path (metres).");
  Number("chunk_travel_m", &d->chunk_travel_m,
         "The chunk searched: the keyframes within this much path before the new one ...");
  Integer("max_chunk_keyframes", &d->max_chunk_keyframes, "... at most this many ...");
  Number("max_range_m", &d->max_range_m, "... their hits up to this range (metres) ...");
  Integer("max_points", &d->max_points, "... at most this many searched.");
  Number("min_gap_m", &d->min_gap_m, "Old keyframes: at least this much graph path beyond it.");
  Number("resolution_m", &d->resolution_m, "The search grid's cell size (metres).");
  Number("max_window_m", &d->max_window_m, "The search window's cap (metres).");
  Integer("branch_and_bound_depth", &d->branch_and_bound_depth, "Levels of the search tree.");
  Number("rotation_window_rad", &d->rotation_window_rad,
         "Beyond this heading window only the turns where the wall directions line up ...");
  Number("min_rotation_peak", &d->min_rotation_peak,
         "... (correlation peaks of at least this share of the strongest) ...");
  Integer("max_rotations", &d->max_rotations, "... at most this many, are searched +- the window.");
  Number("min_score", &d->min_score, "The best pose must score at least this ...");
  Number("distinct_score", &d->distinct_score,
         "... and every pose elsewhere at least this less ...");
  Number("distinct_m", &d->distinct_m, "... elsewhere: farther than this (metres) ...");
  Number("distinct_rad", &d->distinct_rad, "... or turned more than this (radians).");
  Number("min_inlier_fraction", &d->min_inlier_fraction,
         "Refused: fewer of the chunk's points than this share near old walls after ICP ...");
  Integer("min_correspondences", &d->min_correspondences,
          "... or fewer than this many of its points found an old wall ...");
  Number("max_refinement_shift_m", &d->max_refinement_shift_m,
         "... or ICP moved it farther than this from the search's pose (metres).");
  Number("corridor_ratio", &d->corridor_ratio,
         "A corridor: the position's variance along one direction exceeds the other's 1/this.");
  Number("covariance_scale", &d->covariance_scale, "Edge covariance: this * H^-1 of the ICP ...");
  Number("floor_sigma_m", &d->floor_sigma_m, "... plus this sigma squared (metres) ...");
  Number("floor_sigma_rad", &d->floor_sigma_rad, "... and this (radians) on the diagonal.");
  End();
  Begin("loop", "Loop-closure search: candidates near the estimate, verified against submaps.");
  backend::LoopClosureOptions* l = &o->loop;
  Number("min_travel_m", &l->min_travel_m,
         "Candidates: keyframes the robot left at least this far of path ago (metres) ...");
  Number("search_radius_m", &l->search_radius_m,
         "... within this distance of the new keyframe's estimate (metres) ...");
  Number("search_radius_per_m", &l->search_radius_per_m,
         "... growing by this per metre travelled since the last closure ...");
  Number("max_search_radius_m", &l->max_search_radius_m, "... up to this (metres).");
  Integer(
      "wide_search_every", &l->wide_search_every,
      "Every this many keyframes the wide search covers all of max_search_radius_m (0: never).");
  Number("sparse_search_within_m", &l->sparse_search_within_m,
         "While the last closure is less than this much path back (metres) ...");
  Integer("sparse_search_every", &l->sparse_search_every,
          "... only every this-many-th keyframe is searched for closures.");
  Integer("max_candidates", &l->max_candidates,
          "At most this many candidates per keyframe, nearest first ...");
  Number("candidate_spacing_m", &l->candidate_spacing_m,
         "... from submaps at least this far apart along the path (metres).");
  Number("submap_travel_m", &l->submap_travel_m,
         "A submap holds the keyframes within this path distance of its centre (metres) ...");
  Integer("max_submap_keyframes", &l->max_submap_keyframes, "... at most this many of them.");
  Integer("submap_stride", &l->submap_stride,
          "Narrow-search submaps are centred on keyframes with ids a multiple of this.");
  Number("submap_resolution_m", &l->submap_resolution_m, "Submap cell size (metres).");
  Number("submap_max_range_m", &l->submap_max_range_m, "Submap insertion range (metres).");
  Integer("cached_submaps", &l->cached_submaps, "Submaps kept built (least recently used out).");
  Number("max_refinement_shift_m", &l->max_refinement_shift_m,
         "Refused: the fine refinement moved farther than this from the lattice match (metres).");
  Number("min_inlier_fraction", &l->min_inlier_fraction,
         "Refused: fewer than this share of the refined points lie near the submap's walls.");
  Number("refinement_covariance_scale", &l->refinement_covariance_scale,
         "Loop edge covariance: this * H^-1 of the refinement ...");
  Number("floor_sigma_m", &l->floor_sigma_m, "... plus this sigma squared (metres) ...");
  Number("floor_sigma_rad", &l->floor_sigma_rad, "... and this (radians) on the diagonal.");
  Number("two_way_min_shift_m", &l->two_way_min_shift_m,
         "A closure moving the keyframe farther than this from its estimate (metres) ...");
  Number("two_way_tolerance_m", &l->two_way_tolerance_m,
         "... is refused if the candidate's scan matched back lands farther (metres; 0: off) ...");
  Number("two_way_tolerance_rad", &l->two_way_tolerance_rad, "... or turned this much.");
  Number("drift_m", &l->drift_m,
         "Searches look at most this + drift_per_m x path metres from the estimate ...");
  Number("drift_per_m", &l->drift_per_m, "... path: metres travelled between the two keyframes.");
  Number("drift_rad", &l->drift_rad, "... and this + drift_rad_per_m x path radians ...");
  Number("drift_rad_per_m", &l->drift_rad_per_m, "... of it (within each search's own window).");
  Number("drift_prior_score", &l->drift_prior_score,
         "A match at that window's edge scores this much less: the nearest look-alike wins.");
  Number(
      "min_overlap", &l->min_overlap,
      "Candidates whose submap holds less than this share of the scan at the estimate: skipped.");
  Number("ridge_score", &l->ridge_score,
         "Poses within this of the best score (0: off) at least ridge_min_m from it ...");
  Number("ridge_min_m", &l->ridge_min_m,
         "... make a match ambiguous (refused), but for one direction: a corridor closure ...");
  Number("ridge_step_m", &l->ridge_step_m, "... (the test's step, metres).");
  Begin("narrow_search", "Branch-and-bound search while the search radius fits its window.");
  AddCorrelativeSearch(&l->narrow_search);
  End();
  Begin("wide_search", "Branch-and-bound search beyond: metres of drift, +-30 degrees.");
  AddCorrelativeSearch(&l->wide_search);
  End();
  Begin("correlation_grid", "The submaps' correlation grids.");
  Number("smoothing_sigma_m", &l->correlation_grid.smoothing_sigma_m,
         "Near misses score: max over neighbours of p * exp(-d^2 / 2 sigma^2) (metres; 0 off).");
  Integer("max_side_cells", &l->correlation_grid.max_side_cells,
          "Wider or taller windows are clipped around their centre (cells).");
  End();
  Begin("refinement", "Fine step of a loop match: Gauss-Newton on the submap's distance map.");
  AddScanToMapMatcher(&l->refinement);
  End();
  Begin("distance_map", "The distance map of the fine step.");
  AddDistanceMap(&l->distance_map);
  End();
  End();
  Begin("graph", "The Ceres pose graph (SPARSE_NORMAL_CHOLESKY on SuiteSparse).");
  PoseGraphKeys(&o->graph);
  End();
}

void Schema::PoseGraphKeys(backend::PoseGraphOptions* o) {
  Integer("max_iterations", &o->max_iterations, "Levenberg-Marquardt iterations per optimisation.");
  Number("function_tolerance", &o->function_tolerance,
         "Stop when a step lowers the cost by less than this share (Ceres).");
  Number("parameter_tolerance", &o->parameter_tolerance,
         "Stop when a step is smaller than this relative to the poses (Ceres).");
  Number("gradient_tolerance", &o->gradient_tolerance,
         "Stop when the gradient's max-norm falls below this (Ceres).");
  Number("initial_trust_region_radius", &o->initial_trust_region_radius,
         "Levenberg-Marquardt's first trust region (its first damping is about 1 / this).");
  Choice("loop_loss", &o->loop_loss, &backend::ParseLoopLoss, &backend::LoopLossName,
         "none, huber, cauchy", "Robust loss on loop edges (sequential edges get none) ...");
  Number("loop_loss_scale", &o->loop_loss_scale,
         "... and its scale in standard deviations of the whitened residual.");
  Integer("num_threads", &o->num_threads,
          "Threads of the Jacobian evaluation (1 keeps results bit-identical).");
  Integer("linear_initial_guess_min_nodes", &o->linear_initial_guess_min_nodes,
          "A graph's first optimisation from this many nodes up starts from LAGO's linear "
          "estimate when it costs less.");
}

void Schema::AddFrontend(frontend::FastSlamOptions* o) {
  Begin("particles", "The particle set.");
  Integer("count", &o->particles.count, "Number of particles N (--particles).");
  Number("resample_threshold", &o->particles.resample_threshold,
         "Resample when N_eff < resample_threshold * N (0: never, 1: almost always).");
  End();
  Choice("motion", &o->motion, frontend::ParseMotionSource, frontend::MotionSourceName,
         "odometry|laser|imu-velocity|imu-psm",
         "odometry|laser|imu-velocity|imu-psm (--motion; the psm method: odometry or laser).");
  Choice("measurement", &o->measurement, frontend::ParseMeasurementModel,
         frontend::MeasurementModelName, "energy|likelihood-field",
         "Particle weights: energy (Eq. 2) or likelihood-field (--measurement).");
  Choice("map_mode", &o->map_mode, frontend::ParseMapMode, frontend::MapModeName,
         "weighted|per-particle",
         "weighted (one grid, Eq. 2) or per-particle (one grid each; --map-mode).");
  Unsigned("seed", &o->seed, "Seeds every random draw: same seed, input and options, same output.");
  Number("update_distance_m", &o->update_distance_m,
         "The filter updates once the robot moved this far since the last update (metres) ...");
  Number("update_angle_rad", &o->update_angle_rad,
         "... or turned this much (radians); scans in between follow the motion track ...");
  Number("update_interval_s", &o->update_interval_s,
         "... and at least this often while the robot stands still (seconds; 0: never).");
  Number("prior_sigma_m", &o->prior_sigma_m,
         "Refinement prior: sigma_xy = prior_sigma_m + prior_sigma_per_metre * distance ...");
  Number("prior_sigma_per_metre", &o->prior_sigma_per_metre,
         "... growth of the prior's sigma_xy per metre travelled.");
  Number("prior_sigma_rad", &o->prior_sigma_rad,
         "Prior heading sigma = rad + rad_per_rad * |turn| + rad_per_metre * distance ...");
  Number("prior_sigma_rad_per_rad", &o->prior_sigma_rad_per_rad,
         "... growth of the prior's heading sigma per radian turned.");
  Number("prior_sigma_rad_per_metre", &o->prior_sigma_rad_per_metre,
         "... growth of the prior's heading sigma per metre travelled.");
  Number("imu_prior_scale", &o->imu_prior_scale,
         "The prior sigmas are multiplied by this for --motion imu-velocity.");
  Number("sample_scale", &o->sample_scale,
         "The refined pose is drawn from N(optimum, sample_scale^2 * information^-1).");
  Begin("proposal", "Odometry motion-model noise around the predicted motion (the proposal).");
  AddOdometryMotionModel(&o->proposal);
  End();
  Begin("velocity", "The velocity motion model of --motion imu-velocity.");
  Number("alpha1", &o->velocity.alpha1, "alpha1: translational-velocity noise from v.");
  Number("alpha2", &o->velocity.alpha2, "alpha2: translational-velocity noise from w.");
  Number("alpha3", &o->velocity.alpha3, "alpha3: rotational-velocity noise from v.");
  Number("alpha4", &o->velocity.alpha4, "alpha4: rotational-velocity noise from w.");
  Number("alpha5", &o->velocity.alpha5, "alpha5: final-rotation (gamma) noise from v.");
  Number("alpha6", &o->velocity.alpha6, "alpha6: final-rotation (gamma) noise from w.");
  End();
  Number("recovery_noise_scale", &o->recovery_noise_scale,
         "After the weights collapsed the proposal's variances are scaled by this squared.");
  Begin("fusion", "Eq. 1: how odometry and PSM are combined (odometry motion only).");
  Choice("mode", &o->fusion.mode, ParseFusionMode, FusionModeName, "per-direction|scalar",
         "per-direction (information fusion) or scalar (the paper's Eq. 1 blend).");
  Number("scan_gain_m", &o->fusion.scan_gain_m,
         "K_p of Eq. 1 (metres): w_s = K_p / e_psm + |dtheta_odom| (scalar mode).");
  Number("odometry_sigma_m", &o->fusion.odometry_sigma_m,
         "Odometry (per-direction mode): sigma_xy = sigma_m + sigma_per_metre * distance ...");
  Number("odometry_sigma_per_metre", &o->fusion.odometry_sigma_per_metre,
         "... growth of sigma_xy per metre travelled.");
  Number("odometry_sigma_rad", &o->fusion.odometry_sigma_rad,
         "Heading: sigma = rad + rad_per_metre * distance + rad_per_rad * |turn| (radians).");
  Number("odometry_sigma_rad_per_metre", &o->fusion.odometry_sigma_rad_per_metre,
         "... growth of the heading sigma per metre travelled.");
  Number("odometry_sigma_rad_per_rad", &o->fusion.odometry_sigma_rad_per_rad,
         "... growth of the heading sigma per radian turned.");
  Number("low_weight_sum_threshold", &o->fusion.low_weight_sum_threshold,
         "Condition 1: a mean particle weight below this makes the prediction odometry alone.");
  End();
  Number("energy_c", &o->energy_c,
         "Eq. 2: w_p = exp(-c E), E = e_psm + K_T e_position + K_R e_rotation; c per metre.");
  Number("energy_k_t", &o->energy_k_t, "Eq. 2's K_T (refined pose's distance from prediction).");
  Number("energy_k_r", &o->energy_k_r, "Eq. 2's K_R (refined pose's rotation from prediction).");
  Begin("likelihood", "The likelihood field of --measurement likelihood-field.");
  Number("sigma_m", &o->likelihood.sigma_m,
         "Standard deviation of the hit Gaussian around the nearest obstacle (metres).");
  Number("z_hit", &o->likelihood.z_hit, "Weight of the hit term.");
  Number("z_rand", &o->likelihood.z_rand, "Weight of the uniform random term.");
  Number("z_max_m", &o->likelihood.z_max_m, "Range of the uniform random term (metres).");
  End();
  Number("likelihood_scale", &o->likelihood_scale,
         "log w += likelihood_scale * sum log p(z_i) - c (K_T e_position + K_R e_rotation).");
  Boolean("refine", &o->refine, "Refine each sampled pose against the map before weighting it.");
  Begin("matcher", "Scan-to-map refinement: Gauss-Newton on a distance map, prediction as prior.");
  AddScanToMapMatcher(&o->matcher);
  End();
  Begin("distance_map", "The distance map the refinement matches against.");
  AddDistanceMap(&o->distance_map);
  End();
  Integer("threads", &o->threads,
          "Threads of the per-particle loop (weighted maps); results do not depend on it.");
  Number("map_gain", &o->map_gain,
         "Eq. 2's K_m: the log-odds of one scan's insertion are scaled by K_m * w_p.");
  Number("insertion_merge_m", &o->insertion_merge_m,
         "Weighted map: particles within this distance (metres) ...");
  Number("insertion_merge_rad", &o->insertion_merge_rad,
         "... and this angle (radians) of each other are inserted once, weights summed.");
  Integer("max_insertions", &o->max_insertions,
          "Weighted map: at most this many poses inserted per update ...");
  Number("min_insertion_share", &o->min_insertion_share,
         "... those below this share of the weight dropped (the rest renormalised).");
}

void Schema::AddGrid(mapping::OccupancyGridOptions* o) {
  Number("resolution_m", &o->resolution_m, "Side of one square cell (metres; --resolution).");
  Number("hit_log_odds", &o->hit_log_odds,
         "Log-odds added to the end cell of a beam that hit something (logit(0.7)).");
  Number("miss_log_odds", &o->miss_log_odds,
         "Log-odds added to each cell a beam passed through (logit(0.4)); negative.");
  Number("min_log_odds", &o->min_log_odds,
         "Lower clamp of a cell's log-odds, so the map can change its mind; |limit| < 4.");
  Number("max_log_odds", &o->max_log_odds, "Upper clamp of a cell's log-odds; |limit| < 4.");
  Number("max_range_m", &o->max_range_m,
         "Returns beyond this are no-returns; no ray is traced further (metres, <= 8192 cells).");
  Number("max_extent_m", &o->max_extent_m,
         "A run whose map would span more than this a side (metres) is refused, naming the "
         "scan.");
  Number("no_return_clear_m", &o->no_return_clear_m,
         "No-return beams mark free the first min(this, range_max, max_range_m) m; 0 disables.");
  Number("miss_margin_m", &o->miss_margin_m,
         "Cells within this of the surface a beam hit (across it) get weaker misses; 0 disables.");
  Number("miss_margin_scale", &o->miss_margin_scale,
         "... they get this share of miss_log_odds (in (0, 1]): grazing beams keep walls.");
}

void Schema::AddLikelihoodField(mapping::LikelihoodFieldOptions* o) {
  Number("sigma_hit_m", &o->sigma_hit_m,
         "Standard deviation of the hit Gaussian around the nearest obstacle (metres).");
  Number("z_hit", &o->z_hit, "Weight of the hit term (Table 6.3's z_hit).");
  Number("z_rand", &o->z_rand,
         "Weight of the uniform random term z_random / z_max; > 0 keeps scores finite.");
  Number("max_distance_m", &o->max_distance_m,
         "Obstacle distances are clipped here (metres); endpoints off the field get it.");
  Number("occupied_probability", &o->occupied_probability,
         "Grid cells known with p >= this are obstacles (fields built from grids).");
  Integer("beam_stride", &o->beam_stride,
          "Only every beam_stride-th beam (0, k, 2k, ...) is scored.");
  Number("max_range_m", &o->max_range_m,
         "Hits farther than this are skipped; also z_max of the random term (metres).");
}

void Schema::AddLocalization(frontend::MonteCarloLocalizationOptions* o) {
  Integer("particles", &o->particles, "Particles while tracking (--particles).");
  Integer("global_particles", &o->global_particles,
          "Particles of a global localization, uniform over the free pixels.");
  Number("update_distance_m", &o->update_distance_m,
         "The filter updates once odometry moved this far since the last update (metres) ...");
  Number("update_angle_rad", &o->update_angle_rad,
         "... or turned this much (radians); scans in between advance by odometry.");
  Number("initial_sigma_xy_m", &o->initial_sigma_xy_m,
         "Tracking start: Gaussian spread around the given position (metres, 1 sigma) ...");
  Number("initial_sigma_yaw_rad", &o->initial_sigma_yaw_rad, "... and heading (radians, 1 sigma).");
  Number("resample_threshold", &o->resample_threshold,
         "Resample when N_eff < resample_threshold * N.");
  Number("log_likelihood_scale", &o->log_likelihood_scale,
         "A scan's log-likelihood enters the weights multiplied by at most this ...");
  Number("min_effective_fraction", &o->min_effective_fraction,
         "... and by less where needed to keep N_eff >= this share of its value before.");
  Number("hit_extension_cells", &o->hit_extension_cells,
         "Hits are lengthened by this share of the map's pixel size (--hit-extension).");
  Integer("min_scored_beams", &o->min_scored_beams,
          "Scans with fewer scored beams than this only move the particles.");
  Number("alpha_slow", &o->alpha_slow,
         "Augmented MCL: rate of the slow average of the per-beam scan log-likelihood ...");
  Number("alpha_fast", &o->alpha_fast,
         "... and of the fast one; random particles replace max(0, 1 - exp(fast - slow)) ...");
  Number("min_random_fraction", &o->min_random_fraction,
         "... once that share exceeds this (small dips are noise) ...");
  Number("max_random_fraction", &o->max_random_fraction, "... capped at this.");
  Integer("lost_updates", &o->lost_updates,
          "Lost: this many updates in a row far below l_slow start a global search (0: never) ...");
  Number("lost_log_likelihood_drop", &o->lost_log_likelihood_drop,
         "... far meaning l_fast more than this below l_slow (per beam).");
  Number("switch_evidence", &o->switch_evidence,
         "The converged search takes over once it out-fits the tracked cloud by this in sum ...");
  Integer("max_trial_updates", &o->max_trial_updates,
          "... (per beam, over its updates), is dropped once as far behind or after this many.");
  Integer("max_search_updates", &o->max_search_updates,
          "A search not converged after this many updates ends (another may start).");
  Number("jump_radius_m", &o->jump_radius_m,
         "Tracking: a heaviest particle this far from the odometry-moved estimate (metres) ...");
  Number("jump_max_drop", &o->jump_max_drop,
         "... takes over only if it fits within this of l_slow (per beam); else dropped.");
  Number("collapse_sigma_xy_m", &o->collapse_sigma_xy_m,
         "When every weight collapses, particles are jittered by this (metres, 1 sigma) ...");
  Number("collapse_sigma_yaw_rad", &o->collapse_sigma_yaw_rad,
         "... and this (radians, 1 sigma), and the weights restart uniform.");
  Number("converged_radius_m", &o->converged_radius_m,
         "Converged: the cloud's 2-sigma position radius is below this (metres) ...");
  Number("converged_heading_rad", &o->converged_heading_rad,
         "... and its 2-sigma circular heading spread below this (radians).");
  Number("estimate_radius_m", &o->estimate_radius_m,
         "The estimate: weighted mean of the particles this close to the heaviest (metres).");
  Begin("motion", "Odometry motion noise, wider than the model's defaults.");
  AddOdometryMotionModel(&o->motion);
  End();
  Begin("likelihood", "The measurement model while tracking.");
  AddLikelihoodField(&o->likelihood);
  End();
  Begin("global_likelihood", "The measurement model of a global localization until it converges.");
  AddLikelihoodField(&o->global_likelihood);
  End();
  Begin("calibration",
        "Online wheel-odometry calibration against the tracked estimate: d' = s d, "
        "dtheta' = k dtheta + c d.");
  AddOdometryCalibration(&o->calibration);
  End();
  Number("calibration_sample_m", &o->calibration_sample_m,
         "A calibration sample spans this much odometry travel while converged (metres) ...");
  Number("calibration_sample_rad", &o->calibration_sample_rad, "... or this much turn (radians).");
  Number("global_min_effective_fraction", &o->global_min_effective_fraction,
         "Global localization: N_eff may fall at most to this share per update ...");
  Number("global_roughening_xy_m", &o->global_roughening_xy_m,
         "... and every particle is jittered by this per update (metres) ...");
  Number("global_roughening_yaw_rad", &o->global_roughening_yaw_rad, "... and this (radians).");
  Unsigned("seed", &o->seed, "Seed of the filter's random generator (--seed).");
}

void Schema::AddReader(CarmenReaderOptions* o) {
  Boolean("strict", &o->strict,
          "Fail on the first bad line instead of skipping it with a warning (--strict).");
  Integer("max_kept_warnings", &o->max_kept_warnings,
          "How many skipped-line warnings are kept verbatim (and printed).");
  Number("max_odometry_speed_mps", &o->max_odometry_speed_mps,
         "Odometry moving faster than this (m/s) jumped: taken as no motion, with a warning "
         "(0: off).");
}

// ---- Loading.

std::string Where(const std::string& path, const YAML::Mark& mark) {
  if (mark.is_null()) return path + ": ";
  return path + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) + ": ";
}

const char* Describe(const YAML::Node& node) {
  if (node.IsMap()) return "a mapping";
  if (node.IsSequence()) return "a list";
  return "nothing";
}

// `text` with its control characters escaped (\n, \r, \t, \xHH): keys, values and YAML
// messages echo the input, and a line break there would split the one-line error.
std::string Escaped(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') {
      escaped += "\\n";
    } else if (c == '\r') {
      escaped += "\\r";
    } else if (c == '\t') {
      escaped += "\\t";
    } else if (byte < 0x20 || byte == 0x7f) {
      constexpr char kHex[] = "0123456789abcdef";
      escaped += {'\\', 'x', kHex[byte >> 4], kHex[byte & 0xf]};
    } else {
      escaped += c;
    }
  }
  return escaped;
}

std::string Quoted(const std::string& text) { return "'" + Escaped(text) + "'"; }

// "expects a number, got 'abc'".
std::string TypeError(const Field& field, const std::string& text) {
  return "expects " + field.expects + ", got " + Quoted(text);
}

// Applies the mapping `node` (the section `section`, "" at the top) onto the schema.
Status ApplyMapping(const Schema& schema, const YAML::Node& node, const std::string& section,
                    const std::string& file) {
  if (node.IsNull()) return Status::Ok();  // an empty section
  if (!node.IsMap()) {
    return Status::InvalidInput(
        Where(file, node.Mark()) +
        (section.empty() ? std::string("the configuration") : "'" + section + "'") +
        " must be a mapping of keys, got " +
        (node.IsScalar() ? Quoted(node.Scalar()) : Describe(node)));
  }
  std::set<std::string> seen;
  for (const auto& entry : node) {
    const YAML::Node& key_node = entry.first;
    const YAML::Node& value = entry.second;
    if (!key_node.IsScalar())
      return Status::InvalidInput(Where(file, key_node.Mark()) + "keys must be plain names");
    const std::string key = section.empty() ? key_node.Scalar() : section + "." + key_node.Scalar();
    if (!seen.insert(key).second)
      return Status::InvalidInput(Where(file, key_node.Mark()) + "duplicate key " + Quoted(key));
    if (const Field* field = schema.Find(key)) {
      // A missing value's mark points past the key's line.
      const YAML::Mark mark =
          value.IsNull() || value.Mark().is_null() ? key_node.Mark() : value.Mark();
      if (!value.IsScalar())
        return Status::InvalidInput(Where(file, mark) + key + ": expects " + field->expects +
                                    ", got " + Describe(value));
      if (!field->set(value.Scalar()))
        return Status::InvalidInput(Where(file, mark) + key + ": " +
                                    TypeError(*field, value.Scalar()));
    } else if (schema.IsSection(key)) {
      if (Status s = ApplyMapping(schema, value, key, file); !s.ok()) return s;
    } else {
      return Status::InvalidInput(Where(file, key_node.Mark()) + "unknown key " + Quoted(key) +
                                  " (hslam config --dump lists every key)");
    }
  }
  return Status::Ok();
}

std::string Trim(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

}  // namespace

backend::HybridSlamOptions HslamConfig::HybridOptions() const {
  backend::HybridSlamOptions options = hybrid;
  options.filter = FilterOptions();
  options.laser_odometry = laser_odometry;
  options.back_end.psm = laser_odometry.psm;
  return options;
}

frontend::FastSlamOptions HslamConfig::FilterOptions() const {
  frontend::FastSlamOptions options = frontend;
  options.grid = grid;
  return options;
}

namespace {

// Events of a YAML document, none kept: only whether a document follows matters.
class IgnoredEvents : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// Whether the YAML file holds a document after its first. Two steps of the parser, not
// YAML::LoadAll: on some malformed input yaml-cpp 0.7's LoadAll never ends (the config
// fuzzer found one), while each step returns.
bool HasSecondDocument(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  YAML::Parser parser(in);
  IgnoredEvents events;
  return parser.HandleNextDocument(events) && parser.HandleNextDocument(events);
}

}  // namespace

Status LoadConfigFile(const std::string& path, HslamConfig* config) {
  // yaml-cpp opens a directory and then fails reading it with an exception of its own.
  if (std::error_code error; std::filesystem::is_directory(path, error))
    return Status::InvalidInput(path + ": is a directory, not a configuration file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
    // A second document ("---") would be ignored without a word: refuse it.
    if (HasSecondDocument(path))
      return Status::InvalidInput(path +
                                  ": holds more than one YAML document; a "
                                  "configuration is one");
  } catch (const YAML::BadFile&) {
    return Status::InvalidInput(path + ": cannot read the configuration file");
  } catch (const YAML::Exception& e) {
    return Status::InvalidInput(Where(path, e.mark) + "YAML syntax error: " + Escaped(e.msg));
  }
  const Schema schema(config);
  if (Status s = ApplyMapping(schema, root, "", path); !s.ok()) return s;
  return ValidateConfig(*config, path);
}

Status ApplyOverride(const std::string& assignment, HslamConfig* config) {
  const size_t equals = assignment.find('=');
  if (equals == std::string::npos)
    return Status::InvalidInput("--set expects KEY=VALUE, got " + Quoted(assignment));
  const std::string shown = "--set " + Escaped(assignment) + ": ";
  const std::string key = Trim(assignment.substr(0, equals));
  const std::string text = Trim(assignment.substr(equals + 1));
  HslamConfig updated = *config;
  const Schema schema(&updated);
  const Field* field = schema.Find(key);
  if (field == nullptr) {
    if (schema.IsSection(key))
      return Status::InvalidInput(shown + Quoted(key) + " is a section, not a key");
    return Status::InvalidInput(shown + "unknown key " + Quoted(key) +
                                " (hslam config --dump lists every key)");
  }
  if (!field->set(text)) return Status::InvalidInput(shown + TypeError(*field, text));
  *config = updated;
  return Status::Ok();
}

Status ValidateConfig(const HslamConfig& config, const std::string& source) {
  std::string why;
  const auto fail = [&](const char* section) {
    return Status::InvalidInput(source + ": " + section + ": " + why);
  };
  if (!config.laser_odometry.IsValid(&why)) return fail("psm/laser_odometry");
  // The grid first: the filter and the back end hold copies of it.
  if (!config.grid.IsValid(&why)) return fail("grid");
  if (!config.FilterOptions().IsValid(&why)) return fail("frontend");
  if (!config.HybridOptions().IsValid(&why)) return fail("backend");
  if (!config.localization.IsValid(&why)) return fail("localization");
  if (config.reader.max_kept_warnings < 0) {
    why = "max_kept_warnings must be >= 0";
    return fail("reader");
  }
  if (!(config.reader.max_odometry_speed_mps >= 0.0)) {
    why = "max_odometry_speed_mps must be >= 0";
    return fail("reader");
  }
  return Status::Ok();
}

Status BuildConfig(const std::string& path, const std::vector<std::string>& assignments,
                   HslamConfig* config) {
  *config = HslamConfig();
  if (!path.empty())
    if (Status s = LoadConfigFile(path, config); !s.ok()) return s;
  for (const std::string& assignment : assignments)
    if (Status s = ApplyOverride(assignment, config); !s.ok()) return s;
  return assignments.empty() ? Status::Ok() : ValidateConfig(*config, "--set");
}

std::string DumpConfig(const HslamConfig& config) {
  HslamConfig copy = config;
  const Schema schema(&copy);
  std::ostringstream out;
  out << "# HybridSLAM configuration: every key with its value (hslam config --dump).\n"
         "# Use with `hslam map --config FILE`; a file may hold any subset of the keys, the\n"
         "# others keep their defaults. `--set section.key=value` overrides one key.\n";
  std::vector<std::string> open;  // the sections of the previous key
  for (const Field& field : schema.fields()) {
    std::vector<std::string> parts;
    std::stringstream path(field.path);
    for (std::string part; std::getline(path, part, '.');) parts.push_back(part);
    const std::string key = parts.back();
    parts.pop_back();
    size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) ++common;
    std::string section;
    for (size_t i = 0; i < parts.size(); ++i) {
      section += (i > 0 ? "." : "") + parts[i];
      if (i < common) continue;
      const std::string indent(2 * i, ' ');
      out << (i == 0 ? "\n" : "");
      if (const std::string* comment = schema.SectionComment(section))
        out << indent << "# " << *comment << "\n";
      out << indent << parts[i] << ":\n";
    }
    open = parts;
    const std::string indent(2 * parts.size(), ' ');
    out << indent << "# " << field.comment << "\n" << indent << key << ": " << field.get() << "\n";
  }
  return out.str();
}

std::vector<std::string> ConfigKeys() {
  HslamConfig config;
  const Schema schema(&config);
  std::vector<std::string> keys;
  for (const Field& field : schema.fields()) keys.push_back(field.path);
  return keys;
}

}  // namespace hslam::apps
