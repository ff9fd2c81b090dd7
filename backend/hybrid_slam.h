#ifndef HSLAM_BACKEND_HYBRID_SLAM_H_
#define HSLAM_BACKEND_HYBRID_SLAM_H_

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "backend/back_end.h"
#include "backend/scan_alignment.h"
#include "core/log_replay.h"
#include "core/sensor_data.h"
#include "core/status.h"
#include "core/trajectory_io.h"
#include "frontend/fastslam.h"
#include "frontend/front_end.h"
#include "frontend/laser_odometry.h"
#include "mapping/occupancy_grid.h"

// The hybrid pipeline (SPEC §1, §2.8): the FastSLAM front end runs over the log; the best
// particle's keyframes go to the back end, which closes loops and optimises; the corrected
// frame is fed back to the filter; at the end every scan is placed relative to its
// corrected keyframes and the grid is rebuilt from those poses.

namespace hslam::backend {

struct HybridSlamOptions {
  frontend::FastSlamOptions filter;
  frontend::LaserOdometryOptions laser_odometry;
  BackEndOptions back_end;
  // Where the sequential edges' measurements (and the scans' places between keyframes)
  // come from: the best particle's motion, or the laser-odometry track the filter
  // predicts with (locally smoother: no particle switches, no sampling jitter). With
  // --motion imu-velocity, whose track is the IMU's dead reckoning, always the filter.
  enum class SequentialSource { kFilter, kTrack };
  SequentialSource sequential_source = SequentialSource::kTrack;
  // After an optimisation that moved the newest keyframe at least this far, the filter is
  // moved into the corrected frame and its map rebuilt from the corrected keyframes.
  bool feedback = true;
  double feedback_min_shift_m = 0.02;
  double feedback_min_shift_rad = 0.01;
  // The filter's rebuilt map holds the keyframes within this distance of the newest one
  // (metres; 0: all): the filter only ever matches near the robot, and the rebuild then
  // costs the same after an hour as after a minute (the final map holds every scan).
  double feedback_map_radius_m = 40.0;
  // Of those, only the newest keyframe in each cell of this size (metres) and heading
  // quadrant (0: every keyframe): a place driven through for the tenth time costs the
  // rebuild no more than one driven through once.
  double feedback_map_cell_m = 1.0;
  // The run's last scan becomes a keyframe (and is searched for loops) when the robot
  // moved since the last keyframe: a run that ends where it started closes its loop there,
  // where the last scan sees what the first keyframes saw. One a keyframe's spacing short,
  // it sees the start's surroundings from behind, which the first keyframes never saw (the
  // simulated corridor loop: 2 of 5 seeds close only so).
  bool final_keyframe = true;
  // The final pass that refines every placed scan against its neighbours.
  ScanAlignmentOptions alignment;

  bool IsValid(std::string* why) const;
};

// "filter", "track" (false on anything else), and back.
bool ParseSequentialSource(const std::string& name, HybridSlamOptions::SequentialSource* out);
const char* SequentialSourceName(HybridSlamOptions::SequentialSource source);

// Everything a run produced.
struct HybridSlamRun {
  std::unique_ptr<frontend::FastSlam> filter;
  std::unique_ptr<BackEnd> back_end;
  // One corrected pose per scan processed, at the scans' times.
  Trajectory trajectory;
  // Milliseconds per scan, front end and back end together.
  std::vector<double> scan_ms;
  // The back end's last optimisation and the placing of every scan after the last scan
  // (seconds): once per run, so not in scan_ms.
  double finish_time_s = 0.0;
  // What the final alignment pass did.
  ScanAlignmentStats alignment;
  // The laser-odometry track the filter predicted with (its odometry calibration).
  frontend::LaserOdometryStats track;
  // Times the filter was moved into the corrected frame.
  int reanchors = 0;
  double reanchor_time_s = 0.0;
};

class HybridSlamPipeline;

// The pipeline as a stream: messages in time order in (see frontend::FrontEnd for what
// each motion source uses), the current pose estimate of each scan out, and Finish() to
// close the run. Keyframes keep copies of their scans: the caller need not keep any.
class HybridSlam {
 public:
  // The options must be valid (HybridSlamOptions::IsValid); invalid options abort.
  explicit HybridSlam(const HybridSlamOptions& options);
  ~HybridSlam();
  HybridSlam(const HybridSlam&) = delete;
  HybridSlam& operator=(const HybridSlam&) = delete;

  void AddOdometry(const OdometryReading& reading);
  void AddImu(const ImuReading& reading);
  // Takes the next front-laser scan; `pose`, when given, gets the scan's pose as now
  // estimated (the front end's, in the graph's frame). A back-end failure ends the run.
  Status AddScan(const LaserScan& scan, Pose2* pose = nullptr);
  // Closes the run: the last scan as a keyframe, the last optimisation, every scan placed
  // from its corrected keyframes, and the alignment pass over the scans of `log` (the
  // scans given to AddScan, replayed again; only that many are used). Call once; then
  // run() holds the results.
  Status Finish(const LogSource& log);

  HybridSlamRun& run() { return run_; }

 private:
  const HybridSlamOptions options_;
  HybridSlamRun run_;
  std::unique_ptr<frontend::FrontEnd> front_end_;
  std::unique_ptr<HybridSlamPipeline> pipeline_;
  int scans_ = 0;
};

// Runs the pipeline over every front-laser scan of `log`, as `controls` say (a log lacking
// what the motion source needs is InvalidInput); run->scan_ms gets the time per scan.
Status RunHybridSlam(const LogSource& log, const HybridSlamOptions& options, HybridSlamRun* run,
                     const RunControls& controls = {});
inline Status RunHybridSlam(const SensorLog& log, const HybridSlamOptions& options,
                            HybridSlamRun* run, const RunControls& controls = {}) {
  return RunHybridSlam(LoadedLogSource(log), options, run, controls);
}

// The pose of every scan from corrected keyframes: scan s after keyframe a (and before b)
// is placed at G_a · rel_s blended, by time, with where keyframe b puts it, rel_s being the
// front end's pose of s relative to keyframe a (relative_to_keyframe[s], with
// keyframe_of_scan[s] = a; -1 before the first keyframe: placed relative to keyframe 0).
Trajectory PlaceScans(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
                      const std::vector<Pose2>& keyframe_motions,
                      const std::vector<double>& scan_times,
                      const std::vector<int>& keyframe_of_scan,
                      const std::vector<Pose2>& relative_to_keyframe);

// A grid of the keyframe scans at their poses (the filter's map after a correction); with
// a radius, only of the keyframes within it of `center`; with a cell size, only of the
// newest keyframe per cell and heading quadrant.
mapping::OccupancyGrid BuildKeyframeMap(const std::vector<Keyframe>& keyframes,
                                        const std::vector<Pose2>& poses,
                                        const mapping::OccupancyGridOptions& options,
                                        const Eigen::Vector2d& center = Eigen::Vector2d::Zero(),
                                        double radius_m = 0.0, double cell_m = 0.0);

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_HYBRID_SLAM_H_
