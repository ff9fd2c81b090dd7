#ifndef HSLAM_FRONTEND_FASTSLAM_H_
#define HSLAM_FRONTEND_FASTSLAM_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/sensor_data.h"
#include "core/trajectory_io.h"
#include "frontend/fused_prediction.h"
#include "frontend/motion_model.h"
#include "frontend/particle_set.h"
#include "frontend/polar_scan_matcher.h"
#include "frontend/scan_to_map_matcher.h"
#include "mapping/local_distance_map.h"
#include "mapping/occupancy_grid.h"

// The FastSLAM front end of "Fast SLAM using Polar Scan Matching and Particle Weight based
// Occupancy Grid Map for Mobile Robot" (the first paper): the fused prediction of Eq. 1,
// particle weights from the energy of Eq. 2 (or the likelihood field of the IMU + laser
// paper), and the particle-weighted occupancy grid of Eq. 2 (or one grid per particle).
// Each particle's sampled pose is refined against the map before it is weighted, so few
// particles suffice (Grisetti et al.'s improved proposal).

namespace hslam::frontend {

enum class MotionSource {
  kOdometry,     // wheel odometry fused with PSM (Eq. 1), odometry motion model
  kLaser,        // PSM alone (constant-velocity seeded), odometry motion model
  kImuVelocity,  // IMU velocities into the velocity motion model (the paper's VM)
  kImuPsm,       // PSM seeded by IMU dead reckoning into the odometry model (its OM)
};
enum class MeasurementModel { kEnergy, kLikelihoodField };
enum class MapMode { kWeighted, kPerParticle };

// Parses "odometry", "laser", "imu-velocity", "imu-psm" (false on anything else); and the
// other enums' command-line names.
bool ParseMotionSource(const std::string& name, MotionSource* out);
bool ParseMeasurementModel(const std::string& name, MeasurementModel* out);
bool ParseMapMode(const std::string& name, MapMode* out);
const char* MotionSourceName(MotionSource source);
const char* MeasurementModelName(MeasurementModel model);
const char* MapModeName(MapMode mode);

struct FastSlamOptions {
  ParticleSetOptions particles;
  MotionSource motion = MotionSource::kOdometry;
  MeasurementModel measurement = MeasurementModel::kEnergy;
  MapMode map_mode = MapMode::kWeighted;
  // Seeds every random draw; the same seed, input and options give the same output.
  std::uint64_t seed = 1;
  // The filter updates (sample, weight, map, resample) once the robot moved this far
  // since the last update; every scan in between still gets a pose from the motion track.
  double update_distance_m = 0.2;
  double update_angle_rad = 0.1;
  // ... and at least this often while the robot stands still (seconds; 0: never).
  double update_interval_s = 0.0;
  // Uncertainty of the predicted motion, the prior of each particle's refinement:
  // sigma_xy = prior_sigma_m + prior_sigma_per_metre · distance, sigma_yaw =
  // prior_sigma_rad + prior_sigma_rad_per_rad · |turn| + prior_sigma_rad_per_metre · distance.
  double prior_sigma_m = 0.01;
  double prior_sigma_per_metre = 0.05;
  double prior_sigma_rad = 0.005;
  double prior_sigma_rad_per_rad = 0.05;
  double prior_sigma_rad_per_metre = 0.02;
  // The prior sigmas are multiplied by this for --motion imu-velocity.
  double imu_prior_scale = 3.0;
  // The refined pose is drawn from N(optimum, sample_scale² · information⁻¹). Half the
  // spread keeps enough diversity for resampling to choose from without adding jitter
  // the map then absorbs: on intel / aces / fr079 (seeds 1-3) 0.5 gives 0.038-0.044 /
  // 0.086-0.153 / 0.035-0.036 m, 1.0 gives 0.038-0.113 / 0.143-0.221 / 0.036 m.
  double sample_scale = 0.5;
  // Noise of the motion model around the predicted motion: the proposal without
  // refinement, and where recovery starts its (widened) search.
  OdometryMotionModelOptions proposal{0.002, 0.0005, 0.002, 1e-4, 1e-4};
  // The velocity motion model of --motion imu-velocity.
  VelocityMotionModelOptions velocity{0.02, 0.005, 0.005, 0.02, 0.001, 0.001};
  // Variances of the proposal are multiplied by this square after the weights collapsed
  // (the paper's low-weight-sum condition), to find the track again.
  double recovery_noise_scale = 4.0;
  // Eq. 1: how odometry and PSM are combined (odometry motion only).
  FusedPredictionOptions fusion;
  // Eq. 2: w_p = exp(-c E), E = e_psm + K_T e_position + K_R e_rotation; e_psm in metres,
  // e_position (metres) and e_rotation (radians) the refined pose's distance from the
  // particle's prediction.
  double energy_c = 100.0;
  double energy_k_t = 1.0;
  double energy_k_r = 0.5;
  // Likelihood field (alternative): log w += likelihood_scale · Σ log p(z_i) − c (K_T
  // e_position + K_R e_rotation). Beams are not independent; the scale tempers their product.
  LikelihoodModel likelihood;
  double likelihood_scale = 0.1;
  // Refine each sampled pose against the map before weighting it.
  bool refine = true;
  ScanToMapMatcherOptions matcher;
  mapping::LocalDistanceMapOptions distance_map;
  mapping::OccupancyGridOptions grid;
  // Eq. 2's K_m: the log-odds of one scan's insertion are scaled by K_m · w_p.
  double map_gain = 1.0;
  // Weighted map: particles within this distance / angle of each other are inserted once
  // with their summed weight; at most max_insertions poses per update, those below
  // min_insertion_share of the weight dropped (and the rest renormalised).
  double insertion_merge_m = 0.02;
  double insertion_merge_rad = 0.01;
  int max_insertions = 3;
  double min_insertion_share = 0.1;
  // Threads of the per-particle loop (weighted map mode; per-particle maps use one). The
  // output does not depend on it.
  int threads = 2;

  bool IsValid(std::string* why) const;
};

// Inputs of one scan besides the scan itself.
struct FastSlamInput {
  // The motion track at the scan: laser odometry (odometry, laser, imu-psm) or IMU dead
  // reckoning (imu-velocity), in its own frame; only differences are used.
  Pose2 track;
  // Wheel odometry pose at the scan (odometry motion), if known.
  std::optional<Pose2> odometry;
  // The PSM match behind the track's last step (odometry motion: Eq. 1's e_psm,
  // information and corridor flag); null when there is none.
  const PsmResult* psm = nullptr;
};

struct FastSlamStats {
  int scans = 0;
  int updates = 0;
  int resamplings = 0;
  int collapses = 0;
  int low_weight_updates = 0;  // updates that met the paper's low-weight-sum condition
  int refined = 0;             // particle refinements that converged
  int refinements = 0;
  std::vector<double> effective_sample_sizes;  // N_eff after each update's weighting
};

class FastSlam {
 public:
  // The options must be valid (FastSlamOptions::IsValid); invalid options abort.
  explicit FastSlam(const FastSlamOptions& options);
  FastSlam(const FastSlam&) = delete;
  FastSlam& operator=(const FastSlam&) = delete;

  // Processes the next scan (scans in time order). The first scan starts the map at the
  // first odometry pose, or at the origin without odometry.
  void AddScan(const LaserScan& scan, const FastSlamInput& input);

  // Moves the filter into a corrected frame (the back end's feedback, design §9): every
  // particle's pose becomes T_new_old * pose and `map` (built in the new frame) replaces
  // the map, of every particle in per-particle mode. The trajectories recorded so far stay
  // in the frame they were recorded in. Ignored before the first scan.
  void Reanchor(const Pose2& T_new_old, mapping::OccupancyGrid map);

  // The best particle's trajectory, one pose per scan given so far, at the scans' times
  // (after Reanchor: each pose in the frame of its time).
  Trajectory BestTrajectory() const;
  // The map of the best particle (the shared weighted grid in weighted mode).
  const mapping::OccupancyGrid& BestMap() const;
  // The best particle's current pose.
  Pose2 BestPose() const;
  // Forward speed over the last update interval (m/s), for IMU feedback.
  double last_forward_speed_mps() const { return last_forward_speed_mps_; }
  const FastSlamStats& stats() const { return stats_; }
  const ParticleSet& particles() const { return particles_; }
  const FastSlamOptions& options() const { return options_; }

 private:
  void Start(const LaserScan& scan, const FastSlamInput& input);
  // One update, in its phases: the refinement prior, the prediction (Eq. 1), the match
  // window, each particle refined and scored (Eq. 2), the weights, the map, resampling.
  void Update(const LaserScan& scan, const FastSlamInput& input, int scan_index);
  struct UpdateContext {
    Pose2 motion;  // the fused prediction
    double dt = 0.0;
    const OdometryMotionModel* proposal = nullptr;
    Eigen::Matrix3d prior_information;
    Eigen::Vector2d box_min, box_max;  // the distance map's window
    bool weighted_map = true;
  };
  Eigen::Matrix3d PriorInformation(const Pose2& motion) const;
  // Moves every particle by `motion` into predicted_; their mean position.
  Eigen::Vector2d Predict(const Pose2& motion);
  void SetMatchWindow(const Eigen::Vector2d& mean_position, UpdateContext* context);
  void ScoreParticles(const UpdateContext& context);
  void ScoreParticle(int i, const UpdateContext& context);
  void Weigh(double time_s, int scan_index);
  void InsertScan(const LaserScan& scan, bool weighted_map);
  void Resample(bool weighted_map);
  void EndUpdate(const FastSlamInput& input, double time_s, double dt);
  // The motion from the last update to this scan that the prediction uses (robot frame).
  Pose2 PredictedMotion(const FastSlamInput& input) const;
  void InsertWeighted(const LaserScan& scan);
  std::mt19937_64 ParticleRng(int particle) const;

  const FastSlamOptions options_;
  ParticleSet particles_;
  ScanToMapMatcher matcher_;
  OdometryMotionModel proposal_;
  OdometryMotionModel recovery_proposal_;
  VelocityMotionModel velocity_model_;
  mapping::LocalDistanceMap distance_map_;
  // Weighted mode: grids_[0] is the shared grid; per-particle mode: one per particle.
  std::vector<mapping::OccupancyGrid> grids_;
  std::vector<mapping::OccupancyGrid> scratch_grids_;
  std::mt19937_64 resample_rng_;

  // Per scan: its time, its track pose and the update it follows.
  std::vector<double> scan_times_;
  std::vector<Pose2> scan_tracks_;
  // State at the last update.
  Pose2 update_track_;
  std::optional<Pose2> update_odometry_;
  double update_time_s_ = 0.0;
  bool low_weight_sum_ = false;
  double last_forward_speed_mps_ = 0.0;
  // The frame change of the Reanchor calls since the last update (identity if none).
  Pose2 reanchor_since_update_;

  // Scratch of one update, sized once.
  ScanPoints points_;
  std::vector<Pose2> predicted_;
  std::vector<Pose2> refined_;
  std::vector<int> order_;
  // What each particle's correction produced, summed in index order after the loop.
  struct ParticleOutcome {
    bool refined = false;
    bool converged = false;
    bool scored = false;
    double linear_weight = 0.0;
    double delta_log_weight = 0.0;
  };
  std::vector<ParticleOutcome> outcomes_;
  FastSlamStats stats_;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_FASTSLAM_H_
