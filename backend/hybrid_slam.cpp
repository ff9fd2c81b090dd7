#include "backend/hybrid_slam.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <unordered_set>

#include "core/log_replay.h"
#include "core/resource_usage.h"
#include "frontend/fastslam_runner.h"

namespace hslam::backend {

bool ParseSequentialSource(const std::string& name, HybridSlamOptions::SequentialSource* out) {
  if (name == "filter")
    *out = HybridSlamOptions::SequentialSource::kFilter;
  else if (name == "track")
    *out = HybridSlamOptions::SequentialSource::kTrack;
  else
    return false;
  return true;
}

const char* SequentialSourceName(HybridSlamOptions::SequentialSource source) {
  return source == HybridSlamOptions::SequentialSource::kFilter ? "filter" : "track";
}

bool HybridSlamOptions::IsValid(std::string* why) const {
  std::string inner;
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!filter.IsValid(&inner)) return fail("frontend: " + inner);
  if (!laser_odometry.IsValid(&inner)) return fail("laser_odometry: " + inner);
  if (!back_end.IsValid(&inner)) return fail("backend: " + inner);
  if (!alignment.IsValid(&inner)) return fail("alignment: " + inner);
  if (!(feedback_min_shift_m >= 0.0 && feedback_min_shift_rad >= 0.0 &&
        feedback_map_radius_m >= 0.0 && feedback_map_cell_m >= 0.0))
    return fail("feedback shifts, map radius and map cell must be >= 0");
  return true;
}

mapping::OccupancyGrid BuildKeyframeMap(const std::vector<Keyframe>& keyframes,
                                        const std::vector<Pose2>& poses,
                                        const mapping::OccupancyGridOptions& options,
                                        const Eigen::Vector2d& center, double radius_m,
                                        double cell_m) {
  // Newest first, so that a cell keeps its newest keyframe; inserted oldest first.
  std::vector<std::size_t> chosen;
  std::unordered_set<std::int64_t> cells;
  for (std::size_t k = keyframes.size(); k-- > 0;) {
    const Eigen::Vector2d position = poses[k].translation();
    if (radius_m > 0.0 && (position - center).norm() > radius_m) continue;
    if (cell_m > 0.0) {
      // Cell indices offset to stay positive within ±2^20 cells; quadrant in 0..3.
      const auto index = [cell_m](double v) {
        return static_cast<std::int64_t>(std::floor(v / cell_m)) + (std::int64_t{1} << 20);
      };
      const auto quadrant =
          static_cast<std::int64_t>(std::floor((WrapAngle(poses[k].yaw) + M_PI) / (M_PI / 2))) & 3;
      const std::int64_t key = (index(position.x()) << 23) | (index(position.y()) << 2) | quadrant;
      if (!cells.insert(key).second) continue;
    }
    chosen.push_back(k);
  }
  mapping::OccupancyGrid grid(options);
  for (auto it = chosen.rbegin(); it != chosen.rend(); ++it)
    grid.InsertScan(*keyframes[*it].scan, poses[*it]);
  return grid;
}

Trajectory PlaceScans(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
                      const std::vector<Pose2>& keyframe_motions,
                      const std::vector<double>& scan_times,
                      const std::vector<int>& keyframe_of_scan,
                      const std::vector<Pose2>& relative_to_keyframe) {
  Trajectory trajectory;
  trajectory.reserve(scan_times.size());
  const int count = static_cast<int>(keyframes.size());
  for (std::size_t s = 0; s < scan_times.size(); ++s) {
    const int a = std::max(0, keyframe_of_scan[s]);
    const Pose2& rel = relative_to_keyframe[s];
    Pose2 pose = poses[a] * rel;
    if (a + 1 < count && keyframe_of_scan[s] >= 0) {
      // Where keyframe b puts the scan: b's pose, back along the front end's motion a→b.
      const Pose2 from_b = poses[a + 1] * keyframe_motions[a + 1].Inverse() * rel;
      const double span = keyframes[a + 1].time_s - keyframes[a].time_s;
      const double f =
          span > 0.0 ? std::clamp((scan_times[s] - keyframes[a].time_s) / span, 0.0, 1.0) : 0.0;
      pose = Interpolate(pose, from_b, f);
    }
    trajectory.push_back({scan_times[s], pose});
  }
  return trajectory;
}

namespace {

// Below this motion (metres, radians) since the last keyframe the last scan adds nothing.
constexpr double kFinalKeyframeMinMotion = 0.05;

}  // namespace

// The pipeline's state after the filter took a scan: keyframe selection, feedback, and
// each scan's place relative to its keyframe.
class HybridSlamPipeline {
 public:
  // imu-velocity has no laser track: its track is the IMU's dead reckoning, which only
  // seeds the filter, so the filter's own motion is used there whatever the option says
  // (the simulated office with an IMU: ATE 0.17 m from the track, 0.10 from the filter).
  HybridSlamPipeline(const HybridSlamOptions& options, HybridSlamRun* run)
      : options_(options),
        run_(run),
        use_track_(options.sequential_source == HybridSlamOptions::SequentialSource::kTrack &&
                   options.filter.motion != frontend::MotionSource::kImuVelocity) {}

  // `pose`, when given, gets the scan's front-end pose in the graph's frame.
  Status AfterScan(int scan_number, const LaserScan& scan, const frontend::FastSlamInput& input,
                   Pose2* pose_out) {
    frontend::FastSlam& filter = *run_->filter;
    BackEnd& back_end = *run_->back_end;
    const bool updated = filter.stats().updates != updates_seen_ || scan_number == 0;
    if (updated) {
      updates_seen_ = filter.stats().updates;
      update_track_ = input.track;
      update_pose_ = filter.BestPose();
    }
    // The front end's pose of this scan: its last update, moved along the motion track.
    const Pose2 pose = update_pose_ * (update_track_.Inverse() * input.track);
    if (updated) {
      const Pose2 motion = keyframe_pose_.Inverse() * pose;
      const bool first = back_end.keyframes().empty();
      if (first || motion.Norm() >= options_.back_end.keyframe_distance_m ||
          std::abs(motion.yaw) >= options_.back_end.keyframe_angle_rad) {
        const Pose2 measured = MotionSinceKeyframe(input.track, pose);
        MotionEvidence::Guesses sources;
        if (!first) {
          sources[static_cast<int>(MotionSource::kTrack)] = keyframe_track_.Inverse() * input.track;
          sources[static_cast<int>(MotionSource::kFilter)] = keyframe_pose_.Inverse() * pose;
          if (input.odometry && keyframe_odometry_)
            sources[static_cast<int>(MotionSource::kOdometry)] =
                keyframe_odometry_->Inverse() * *input.odometry;
        }
        BackEnd::Update update;
        if (Status s = back_end.AddKeyframe(scan, scan_number, first ? pose : measured, &update,
                                            first ? nullptr : &sources);
            !s.ok())
          return s;
        keyframe_odometry_ = input.odometry;
        keyframe_motions_.push_back(first ? Pose2() : measured);
        keyframe_pose_ = pose;
        keyframe_track_ = input.track;
        if (update.optimized && options_.feedback) Feedback(&filter, back_end);
      }
    }
    last_scan_ = scan;  // copied into last_scan_'s buffers: no allocation once grown
    last_scan_number_ = scan_number;
    last_track_ = input.track;
    scan_times_.push_back(scan.time_s);
    keyframe_of_scan_.push_back(static_cast<int>(back_end.keyframes().size()) - 1);
    // Recomputed: a feedback above moved the frame.
    const Pose2 now = update_pose_ * (update_track_.Inverse() * input.track);
    relative_.push_back(use_track_ ? keyframe_track_.Inverse() * input.track
                                   : keyframe_pose_.Inverse() * now);
    if (pose_out != nullptr) *pose_out = now;
    return Status::Ok();
  }

  // The run's last scan becomes a keyframe when it is none and the robot moved since the
  // last one: a run that ends where it began then closes its loop where the last scan sees
  // what the first keyframes saw.
  Status AddFinalKeyframe() {
    BackEnd& back_end = *run_->back_end;
    if (!options_.final_keyframe || last_scan_number_ < 0 || back_end.keyframes().empty() ||
        back_end.keyframes().back().scan_index == last_scan_number_)
      return Status::Ok();
    const Pose2 measured =
        MotionSinceKeyframe(last_track_, update_pose_ * (update_track_.Inverse() * last_track_));
    if (measured.Norm() < kFinalKeyframeMinMotion &&
        std::abs(measured.yaw) < kFinalKeyframeMinMotion)
      return Status::Ok();
    if (Status s = back_end.AddKeyframe(last_scan_, last_scan_number_, measured); !s.ok()) return s;
    keyframe_motions_.push_back(measured);
    keyframe_of_scan_.back() = static_cast<int>(back_end.keyframes().size()) - 1;
    relative_.back() = Pose2();
    return Status::Ok();
  }

  // The sequential edge's measurement from the last keyframe to a scan at front-end pose
  // `pose` and track pose `track`: the track's motion, or the filter's.
  Pose2 MotionSinceKeyframe(const Pose2& track, const Pose2& pose) const {
    return use_track_ ? keyframe_track_.Inverse() * track : keyframe_pose_.Inverse() * pose;
  }

  Trajectory Place() const {
    return PlaceScans(run_->back_end->keyframes(), run_->back_end->poses(), keyframe_motions_,
                      scan_times_, keyframe_of_scan_, relative_);
  }

 private:
  // Moves the filter into the graph's frame when the newest keyframe moved enough.
  void Feedback(frontend::FastSlam* filter, const BackEnd& back_end) {
    const Pose2 corrected = back_end.poses().back();
    const Pose2 shift = keyframe_pose_.Inverse() * corrected;
    if (shift.Norm() < options_.feedback_min_shift_m &&
        std::abs(shift.yaw) < options_.feedback_min_shift_rad)
      return;
    const Stopwatch stopwatch;
    const Pose2 T_new_old = corrected * keyframe_pose_.Inverse();
    filter->Reanchor(T_new_old,
                     BuildKeyframeMap(back_end.keyframes(), back_end.poses(), options_.filter.grid,
                                      corrected.translation(), options_.feedback_map_radius_m,
                                      options_.feedback_map_cell_m));
    update_pose_ = T_new_old * update_pose_;
    keyframe_pose_ = corrected;
    ++run_->reanchors;
    run_->reanchor_time_s += stopwatch.ElapsedSeconds();
  }

  const HybridSlamOptions& options_;
  HybridSlamRun* run_;
  const bool use_track_;
  int updates_seen_ = 0;
  Pose2 update_track_;
  Pose2 update_pose_;
  Pose2 keyframe_pose_;
  Pose2 keyframe_track_;
  std::optional<Pose2> keyframe_odometry_;
  std::vector<Pose2> keyframe_motions_;
  std::vector<double> scan_times_;
  std::vector<int> keyframe_of_scan_;
  std::vector<Pose2> relative_;
  LaserScan last_scan_;
  int last_scan_number_ = -1;
  Pose2 last_track_;
};

HybridSlam::HybridSlam(const HybridSlamOptions& options) : options_(options) {
  if (std::string why; !options_.IsValid(&why)) {
    std::fprintf(stderr, "HybridSlam: invalid options: %s\n", why.c_str());
    std::abort();
  }
  run_.filter = std::make_unique<frontend::FastSlam>(options_.filter);
  run_.back_end = std::make_unique<BackEnd>(options_.back_end);
  front_end_ = std::make_unique<frontend::FrontEnd>(options_.laser_odometry, run_.filter.get());
  pipeline_ = std::make_unique<HybridSlamPipeline>(options_, &run_);
}

HybridSlam::~HybridSlam() = default;

void HybridSlam::AddOdometry(const OdometryReading& reading) { front_end_->AddOdometry(reading); }

void HybridSlam::AddImu(const ImuReading& reading) { front_end_->AddImu(reading); }

Status HybridSlam::AddScan(const LaserScan& scan, Pose2* pose) {
  const frontend::FastSlamInput& input = front_end_->AddScan(scan);
  return pipeline_->AfterScan(scans_++, scan, input, pose);
}

Status HybridSlam::Finish(const LogSource& log) {
  const Stopwatch finish;
  run_.track = front_end_->track_stats();
  if (Status s = pipeline_->AddFinalKeyframe(); !s.ok()) return s;
  if (Status s = run_.back_end->Finish(); !s.ok()) return s;
  run_.trajectory = pipeline_->Place();
  if (options_.alignment.enabled)
    if (Status s =
            AlignScansToNeighbours(log, options_.alignment, &run_.trajectory, &run_.alignment);
        !s.ok())
      return s;
  run_.finish_time_s = finish.ElapsedSeconds();
  return Status::Ok();
}

Status RunHybridSlam(const LogSource& log, const HybridSlamOptions& options, HybridSlamRun* run,
                     const RunControls& controls) {
  if (std::string why; !options.IsValid(&why)) return Status::InvalidInput(why);
  if (Status s = frontend::CheckInputs(log, options.filter.motion); !s.ok()) return s;
  HybridSlam slam(options);
  // The replay's sink: the pipeline.
  struct Sink {
    HybridSlam& slam;
    void AddOdometry(const OdometryReading& reading) { slam.AddOdometry(reading); }
    void AddImu(const ImuReading& reading) { slam.AddImu(reading); }
    Status AddScan(const LaserScan& scan) { return slam.AddScan(scan); }
  } sink{slam};
  std::vector<double> scan_ms;
  scan_ms.reserve(log.counts().front_scans);
  RunControls timed = controls;
  timed.on_scan = [&scan_ms, &controls](int scan, double ms) {
    scan_ms.push_back(ms);
    if (controls.on_scan) controls.on_scan(scan, ms);
  };
  if (Status s = ReplayLog(log, timed, sink); !s.ok()) return s;
  if (Status s = slam.Finish(log); !s.ok()) return s;
  *run = std::move(slam.run());
  run->scan_ms = std::move(scan_ms);
  return Status::Ok();
}

}  // namespace hslam::backend
