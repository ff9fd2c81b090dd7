// hslam refine: the back end alone over an earlier hybrid run (design §1 offline map
// refinement, §2.8, §3). The run's keyframes, at their corrected poses, and its sequential
// edges go into a new back end built from the configuration's backend section, which
// searches the loop closures again and optimises; every scan is then placed between the
// new keyframe poses and the map rebuilt from them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/back_end_outputs.h"
#include "apps/commands.h"
#include "apps/config.h"
#include "apps/interrupt.h"
#include "apps/output_transaction.h"
#include "apps/progress.h"
#include "apps/run_outputs.h"
#include "backend/back_end.h"
#include "backend/hybrid_slam.h"
#include "core/carmen_reader.h"
#include "core/resource_usage.h"
#include "core/trajectory_io.h"
#include "mapping/trajectory_map_builder.h"

namespace hslam::apps {
namespace {

constexpr const char* kPrefix = "hslam refine: ";
// A keyframe or a trajectory pose belongs to the log's scan of the same time, within this
// (seconds): the TUM files keep microseconds.
constexpr double kTimeToleranceS = 1e-3;
// A keyframe's pose and the earlier trajectory's pose of its scan agree within this.
constexpr double kPoseToleranceM = 0.05;
constexpr double kPoseToleranceRad = 0.05;

constexpr const char* kSummary =
    "Re-runs the back end of an earlier 'hslam map --method hybrid' run without its front\n"
    "end (offline map refinement): reads RUN_DIR/keyframes.tum, RUN_DIR/graph.g2o,\n"
    "RUN_DIR/trajectory.tum and the run's log; gives a new back end the keyframes at their\n"
    "corrected poses and the run's sequential edges, searches the loop closures again and\n"
    "optimises; places every scan between the new keyframe poses and rebuilds the map.\n"
    "The earlier run's loop edges are not reused. Writes DIR/trajectory.tum, DIR/map.pgm +\n"
    "DIR/map.yaml, DIR/map.png, DIR/report.json, DIR/graph.g2o and DIR/keyframes.tum.\n"
    "Settings: the defaults (hslam config --dump), then --config FILE, then each --set\n"
    "KEY=VALUE. The backend section applies (loop search, consistency, optimisation, graph),\n"
    "but for what the earlier run fixed: keyframe thresholds, sequential edges and feedback;\n"
    "so do grid and reader. Missing or inconsistent run files are errors (exit code 2).";

// A time stamp as the TUM files write it.
std::string Time(double time_s) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6f", time_s);
  return buffer;
}

// The earlier run: its back end, its trajectory and, once matched to the log, the scan of
// every keyframe. Trajectory pose k is the log's scan k (a partial run placed a prefix).
struct EarlierRun {
  std::string dir;
  BackEndRecord back_end;
  Trajectory trajectory;
  std::vector<int> keyframe_scans;
};

// Reads RUN_DIR/keyframes.tum, graph.g2o and trajectory.tum (before the log: a missing
// file fails at once).
Status ReadEarlierRun(const std::string& dir, EarlierRun* run) {
  run->dir = dir;
  if (Status s = ReadBackEndOutputs(dir, &run->back_end); !s.ok()) return s;
  return ReadTumTrajectory(dir + "/trajectory.tum", &run->trajectory);
}

// Matches the trajectory's poses and the keyframes to the log's front-laser scans by time.
Status MatchToLog(const std::vector<double>& scan_times, EarlierRun* run) {
  const std::string trajectory_path = run->dir + "/trajectory.tum";
  if (run->trajectory.size() > scan_times.size())
    return Status::InvalidInput(trajectory_path + ": " + std::to_string(run->trajectory.size()) +
                                " poses, but the log has " + std::to_string(scan_times.size()) +
                                " front-laser scans");
  for (std::size_t k = 0; k < run->trajectory.size(); ++k)
    if (std::abs(run->trajectory[k].time_s - scan_times[k]) > kTimeToleranceS)
      return Status::InvalidInput(trajectory_path + ": pose " + std::to_string(k) + " (t " +
                                  Time(run->trajectory[k].time_s) + ") is not at the log's scan " +
                                  std::to_string(k) + " (t " + Time(scan_times[k]) + ")");
  // Keyframe times increase (ReadBackEndOutputs), so one pass over the scans finds them.
  const Trajectory& keyframes = run->back_end.keyframes;
  const int placed = static_cast<int>(run->trajectory.size());
  run->keyframe_scans.clear();
  int s = 0;
  for (std::size_t i = 0; i < keyframes.size(); ++i) {
    const double t = keyframes[i].time_s;
    while (s + 1 < placed && scan_times[s] < t - kTimeToleranceS) ++s;
    // Of two scans within the tolerance, the nearer.
    if (s + 1 < placed && std::abs(scan_times[s + 1] - t) < std::abs(scan_times[s] - t)) ++s;
    if (placed == 0 || std::abs(scan_times[s] - t) > kTimeToleranceS ||
        (!run->keyframe_scans.empty() && s <= run->keyframe_scans.back()))
      return Status::InvalidInput(run->dir + "/keyframes.tum: keyframe " + std::to_string(i) +
                                  " (t " + Time(t) +
                                  ") matches no scan of the log placed in trajectory.tum "
                                  "(within 1 ms)");
    // The run placed each keyframe's scan at the keyframe's pose: files of different runs
    // (or of another log whose scans fall at the same times) disagree.
    const Pose2 difference = keyframes[i].pose.Inverse() * run->trajectory[s].pose;
    if (difference.Norm() > kPoseToleranceM || std::abs(difference.yaw) > kPoseToleranceRad)
      return Status::InvalidInput(run->dir + "/keyframes.tum: keyframe " + std::to_string(i) +
                                  " is " + Num(difference.Norm()) + " m, " +
                                  Num(std::abs(difference.yaw)) +
                                  " rad from trajectory.tum's pose of its scan (not one run)");
    run->keyframe_scans.push_back(s);
  }
  return Status::Ok();
}

// Every scan the earlier run placed, at its place relative to its keyframe (the last one
// at or before it; keyframe 0 before the first) carried over to the new keyframe poses.
// The keyframe motions are the earlier corrected ones, the frame the relative places are
// in: with unchanged keyframe poses the earlier trajectory comes back.
Trajectory PlaceEarlierScans(const EarlierRun& run, const backend::BackEnd& back_end,
                             int placed_scans) {
  const Trajectory& old_keyframes = run.back_end.keyframes;
  const int count = static_cast<int>(back_end.keyframes().size());
  std::vector<Pose2> motions(count);
  for (int i = 1; i < count; ++i)
    motions[i] = old_keyframes[i - 1].pose.Inverse() * old_keyframes[i].pose;
  std::vector<double> times;
  std::vector<int> keyframe_of_scan;
  std::vector<Pose2> relative;
  times.reserve(placed_scans);
  keyframe_of_scan.reserve(placed_scans);
  relative.reserve(placed_scans);
  int a = -1;
  for (int s = 0; s < placed_scans; ++s) {
    while (a + 1 < count && run.keyframe_scans[a + 1] <= s) ++a;
    times.push_back(run.trajectory[s].time_s);
    keyframe_of_scan.push_back(a);
    relative.push_back(old_keyframes[std::max(a, 0)].pose.Inverse() * run.trajectory[s].pose);
  }
  return backend::PlaceScans(back_end.keyframes(), back_end.poses(), motions, times,
                             keyframe_of_scan, relative);
}

}  // namespace

int RunRefineCommand(int argc, char** argv) {
  ArgumentParser parser("refine", kSummary);
  parser.AddPositional("RUN_DIR", "output folder of an earlier hslam map --method hybrid run");
  parser.AddOption("--log", "LOG", "the earlier run's log (CARMEN, or ROS 2 bag in MCAP)",
                   std::nullopt, true);
  parser.AddOption("--out", "DIR", "output folder (created if missing)", std::nullopt, true);
  parser.AddFlag("--quiet", "print nothing but errors (no progress)");
  AddConfigurationOptions("backend.loop.max_candidates=4", &parser);
  AddBagOptions(&parser);
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;

  const Stopwatch wall;
  HslamConfig config;
  if (Status s = BuildConfig(parser.Get("--config"), parser.GetAll("--set"), &config); !s.ok())
    return ExitCodeFor(Status::InvalidInput(kPrefix + s.message()));
  const std::string run_dir = parser.Positional(0);
  const std::string out = parser.Get("--out");
  // The run's files are the input: replacing them would lose the earlier run.
  if (std::error_code error; std::filesystem::equivalent(run_dir, out, error))
    return ExitCodeFor(
        Status::InvalidInput(kPrefix + std::string("--out ") + out +
                             " is RUN_DIR; refine writes a new run, give another folder"));
  // From here on Ctrl-C stops adding keyframes; the scans before the first keyframe left
  // out are placed and written, marked partial.
  const InterruptFlag interrupt;
  // DIR is locked and known to be writable before anything is read.
  std::unique_ptr<OutputTransaction> transaction;
  if (Status s = OutputTransaction::Begin(out, RunOutputNames(), &transaction); !s.ok())
    return ExitCodeFor(s);
  EarlierRun earlier;
  if (Status s = ReadEarlierRun(run_dir, &earlier); !s.ok()) return ExitCodeFor(s);
  const bool quiet = parser.Has("--quiet");
  const std::string log_path = parser.Get("--log");
  // The log is streamed: one replay for the scans' times, one for the keyframes' scans,
  // one for the map.
  std::unique_ptr<RecordedLog> stream;
  bag::BagReaderOptions bag_options;
  if (Status s = GetBagOptions(parser, &bag_options); !s.ok()) return ExitCodeFor(s);
  if (Status s = OpenLogForMapping(log_path, config.reader, bag_options, quiet, &stream); !s.ok())
    return ExitCodeFor(s);
  const auto reread_failure = [&log_path](const Status& s) {
    return ExitCodeFor(Status::InvalidInput(log_path + ": " + s.message()));
  };
  std::vector<double> scan_times;
  scan_times.reserve(stream->counts().front_scans);
  if (Status s = ForEachScan(*stream,
                             [&](int, const LaserScan& scan) {
                               scan_times.push_back(scan.time_s);
                               return true;
                             });
      !s.ok())
    return reread_failure(s);
  if (Status s = MatchToLog(scan_times, &earlier); !s.ok()) return ExitCodeFor(s);
  const BackEndRecord& record = earlier.back_end;
  const int keyframe_count = static_cast<int>(record.keyframes.size());
  std::vector<LaserScan> keyframe_scans(keyframe_count);
  int copied = 0;
  if (Status s =
          ForEachScan(*stream,
                      [&](int index, const LaserScan& scan) {
                        if (copied < keyframe_count && index == earlier.keyframe_scans[copied])
                          keyframe_scans[copied++] = scan;
                        return copied < keyframe_count;
                      });
      !s.ok())
    return reread_failure(s);

  ProgressReporter progress("hslam refine", "keyframes",
                            quiet ? Verbosity::kQuiet : Verbosity::kNormal);
  progress.Start();
  backend::BackEnd back_end(config.HybridOptions().back_end);
  const int placed_scans = static_cast<int>(earlier.trajectory.size());
  std::vector<double> scan_ms(placed_scans, 0.0);
  for (int i = 0; i < keyframe_count && !interrupt.raised(); ++i) {
    const Stopwatch stopwatch;
    const int scan_index = earlier.keyframe_scans[i];
    const backend::PoseGraphEdge* sequential = i > 0 ? &record.sequential[i - 1] : nullptr;
    if (Status s = back_end.AddKeyframeWithEdge(keyframe_scans[i], scan_index,
                                                record.keyframes[i].pose, sequential);
        !s.ok())
      return ExitCodeFor(s.code() == Status::Code::kInvalidInput
                             ? Status::InvalidInput(run_dir + "/graph.g2o: " + s.message())
                             : s);
    keyframe_scans[i] = LaserScan();  // the back end keeps its own copy
    scan_ms[scan_index] += stopwatch.ElapsedMs();
    progress.Update(i + 1, keyframe_count);
  }
  const Stopwatch finish;
  if (Status s = back_end.Finish(); !s.ok()) return ExitCodeFor(s);
  progress.Finish();
  const int refined = static_cast<int>(back_end.keyframes().size());
  const bool partial = refined < keyframe_count;
  // No keyframe, no frame to place a scan in.
  const int mapped_scans = !partial      ? placed_scans
                           : refined > 0 ? earlier.keyframe_scans[refined]
                                         : 0;
  if (mapped_scans == 0 && interrupt.raised())
    return NothingWritten("hslam refine", interrupt, out);
  scan_ms.resize(mapped_scans);
  const double finish_s = finish.ElapsedSeconds();

  const Trajectory trajectory = PlaceEarlierScans(earlier, back_end, mapped_scans);
  if (Status s = mapping::CheckMapExtent(trajectory, config.grid); !s.ok())
    return ExitCodeFor(Status::InvalidInput(log_path + ": " + s.message()));
  mapping::OccupancyGrid grid;
  if (Status s = mapping::BuildMapFromTrajectory(*stream, trajectory, config.grid, &grid); !s.ok())
    return reread_failure(s);

  RunReport report;
  report.log_path = log_path;
  report.method = "refine";
  report.config_path = parser.Get("--config");
  report.config_overrides = parser.GetAll("--set");
  report.scans_read = static_cast<int>(scan_times.size());
  report.scans_processed = mapped_scans;
  report.partial = partial;
  report.skipped_lines = stream->summary().skipped_lines;
  report.odometry_jumps = stream->summary().odometry_jumps;
  report.reordered_messages = stream->summary().reordered_messages;
  report.log_duration_s = stream->duration_s();
  report.per_scan = Summarize(scan_ms);
  FillBackEndReport(back_end.stats(), &report);
  report.method_counters.emplace_back("finish_s", finish_s);
  report.method_counters.emplace_back("earlier_loops", static_cast<double>(record.loops.size()));
  report.wall_time_s = wall.ElapsedSeconds();
  const std::string& staging = transaction->staging_dir();
  if (Status s = WriteRunOutputs(staging, trajectory, grid, report); !s.ok())
    return ExitCodeFor(transaction->AsWrittenToDir(s));
  if (Status s = WriteBackEndOutputs(staging, back_end); !s.ok())
    return ExitCodeFor(transaction->AsWrittenToDir(s));
  if (Status s = transaction->Commit(); !s.ok()) return ExitCodeFor(s);
  if (partial) {
    std::fprintf(stderr,
                 "hslam refine: interrupted after %d of %d keyframes; wrote partial outputs to "
                 "%s\n",
                 refined, keyframe_count, out.c_str());
    return interrupt.exit_code();
  }
  if (!quiet) {
    std::printf("%s: %d scans, %d keyframes of %s refined in %.2f s (%.3f ms/scan)\n",
                log_path.c_str(), report.scans_processed, refined, run_dir.c_str(),
                wall.ElapsedSeconds(), report.per_scan.mean_ms);
    std::string counters = "refine:";
    for (const auto& [name, value] : report.method_counters)
      counters += " " + name + " " + Num(value) + ",";
    counters.pop_back();
    std::printf("%s\n", counters.c_str());
    std::printf(
        "wrote %s/{trajectory.tum, map.pgm, map.yaml, map.png, report.json, graph.g2o, "
        "keyframes.tum}\n",
        out.c_str());
  }
  return 0;
}

}  // namespace hslam::apps
