// hslam compare: runs `hslam map` once per method (child processes of this binary, a few at
// a time), scores every trajectory against relations or a ground truth, and writes one
// table (markdown + JSON) and two plots. Which methods exist is the map command's business:
// each method is first offered to `hslam map` itself, so a new method needs no change here.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.h"
#include "apps/html_report.h"
#include "core/file_io.h"
#include "core/json_writer.h"
#include "core/resource_usage.h"
#include "core/trajectory_io.h"
#include "evaluation/metrics_json.h"
#include "evaluation/plots.h"
#include "evaluation/relations.h"
#include "evaluation/trajectory_metrics.h"
#include "mapping/map_io.h"

extern char** environ;

namespace hslam::apps {
namespace {

using evaluation::RelationErrorStatistics;

constexpr const char* kPrefix = "hslam compare: ";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A log path no process can create: the map command, offered it, checks its method and
// motion options and then fails on this path, so that failure means "method accepted".
constexpr const char* kProbeLog = "/proc/self/hslam-compare-probe-no-such-log.clf";

constexpr const char* kSummary =
    "Runs `hslam map` on LOG once per method of LIST (comma separated; METHOD or\n"
    "METHOD:MOTION, e.g. odometry,psm,psm:laser), up to --jobs at a time, scores each\n"
    "trajectory with the relation metric (--relations) or ATE/RPE (--groundtruth), and writes\n"
    "DIR/table.md, DIR/table.json, DIR/trajectories.png (all trajectories over the best run's\n"
    "map: hybrid, then frontend, then psm), DIR/errors.png (error over time), DIR/report.html\n"
    "(all of it in one self-contained page) and each run's outputs in DIR/runs/NAME/.\n"
    "--config FILE and every --set KEY=VALUE are passed on to each run's hslam map.";

// One entry of --methods: `psm:laser` runs `hslam map --method psm --motion laser`.
struct MethodSpec {
  std::string name;    // as given
  std::string method;  // --method
  std::string motion;  // --motion; empty: the map command's default
  std::string dir;     // DIR/runs/<name with ':' as '-'>
};

// One run: the child's outcome, what its report.json says and its scores.
struct RunResult {
  MethodSpec spec;
  std::string error;  // empty when the run succeeded and was scored
  double process_wall_s = kNaN;
  Trajectory trajectory;
  std::string motion;  // from report.json (the default resolved)
  double wall_time_s = kNaN, ms_mean = kNaN, ms_median = kNaN, ms_max = kNaN, peak_mib = kNaN;
  int scans_processed = 0, keyframes = 0, loop_closures_accepted = 0, loop_closures_rejected = 0;
  evaluation::RelationMetricResult relations;
  evaluation::AteResult ate;
  evaluation::RpeResult rpe;
  double primary_error = kNaN;  // all-relations translational mean, or ATE rmse
};

std::string Format(const char* format, double value) {
  if (!std::isfinite(value)) return "—";
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// Four significant digits or so, without exponents: 0.01312, 0.2240, 1.871, 11.33, 142.7.
std::string Short(double value) {
  const double a = std::abs(value);
  return Format(a >= 100 ? "%.1f" : a >= 10 ? "%.2f" : a >= 1 ? "%.3f" : "%.4f", value);
}

bool ValidName(const std::string& text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
  });
}

Status ParseMethods(const std::string& list, const std::string& out,
                    std::vector<MethodSpec>* specs) {
  std::set<std::string> seen;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    std::string name = list.substr(start, comma - start);
    name.erase(0, name.find_first_not_of(' '));
    name.erase(name.find_last_not_of(' ') + 1);
    start = comma + 1;
    const std::size_t colon = name.find(':');
    MethodSpec spec;
    spec.name = name;
    spec.method = name.substr(0, colon);
    if (colon != std::string::npos) spec.motion = name.substr(colon + 1);
    if (!ValidName(spec.method) || (colon != std::string::npos && !ValidName(spec.motion)))
      return Status::InvalidInput(std::string(kPrefix) + "--methods: bad entry '" + name +
                                  "' (METHOD or METHOD:MOTION, comma separated)");
    if (!seen.insert(name).second)
      return Status::InvalidInput(std::string(kPrefix) + "--methods: '" + name + "' twice");
    std::string dir_name = name;
    std::replace(dir_name.begin(), dir_name.end(), ':', '-');
    spec.dir = out + "/runs/" + dir_name;
    specs->push_back(spec);
  }
  return Status::Ok();
}

// Starts `hslam map LOG --out RUN --method M [--motion X] SETTINGS --quiet` (this binary),
// its stderr on `stderr_fd`; `settings` are the --config and --set arguments every run
// gets. Returns the pid, or -1 with the reason in *why.
pid_t StartMap(const MethodSpec& spec, const std::string& log,
               const std::vector<std::string>& settings, int stderr_fd, std::string* why) {
  std::vector<std::string> args = {"hslam", "map", log, "--out", spec.dir, "--method", spec.method};
  if (!spec.motion.empty()) args.insert(args.end(), {"--motion", spec.motion});
  args.insert(args.end(), settings.begin(), settings.end());
  args.push_back("--quiet");
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, stderr_fd, 2);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    *why = std::string("cannot start hslam map: ") + std::strerror(error);
    return -1;
  }
  return pid;
}

// The exit code of a finished child (128 + signal when killed).
int ExitCodeOf(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 1;
}

std::string FirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) return line;
  return "";
}

// Offers the method to the map command with a log that cannot exist: accepted methods get
// as far as opening the log, refused ones fail before with the map command's reason. Its
// stderr comes through a pipe, so nothing is written anywhere. The settings are checked
// the same way: the map command reads them before the log.
Status ProbeMethod(const MethodSpec& spec, const std::vector<std::string>& settings) {
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0)
    return Status::Internal(std::string(kPrefix) + "pipe: " + std::strerror(errno));
  std::string why;
  const pid_t pid = StartMap(spec, kProbeLog, settings, pipe_fds[1], &why);
  close(pipe_fds[1]);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = read(pipe_fds[0], buffer, sizeof(buffer))) != 0;) {
    if (n > 0)
      text.append(buffer, static_cast<std::size_t>(n));
    else if (errno != EINTR)
      break;
  }
  close(pipe_fds[0]);
  if (pid < 0) return Status::Internal(kPrefix + why);
  int wait_status = 0;
  while (waitpid(pid, &wait_status, 0) < 0 && errno == EINTR) {
  }
  text.erase(0, text.find_first_not_of('\n'));
  const std::string line = text.substr(0, text.find('\n'));
  if (ExitCodeOf(wait_status) == 0 || line.rfind(kProbeLog, 0) == 0) return Status::Ok();
  return Status::InvalidInput(std::string(kPrefix) + "method '" + spec.name +
                              "' refused by hslam map: " + line);
}

// Runs every method, at most `jobs` at once; fills error and process_wall_s.
void RunAll(const std::string& log, const std::vector<std::string>& settings, int jobs, bool quiet,
            std::vector<RunResult>* runs) {
  std::vector<std::pair<pid_t, std::size_t>> running;
  std::vector<Stopwatch> clocks(runs->size());
  std::size_t next = 0, done = 0;
  while (done < runs->size()) {
    while (next < runs->size() && static_cast<int>(running.size()) < jobs) {
      RunResult& run = (*runs)[next];
      // An earlier compare's outputs must not pass for this run's.
      std::error_code ignored;
      std::filesystem::remove(run.spec.dir + "/trajectory.tum", ignored);
      std::filesystem::remove(run.spec.dir + "/report.json", ignored);
      clocks[next] = Stopwatch();
      pid_t pid = -1;
      if (const Status s = EnsureDirectory(run.spec.dir); !s.ok()) {
        run.error = s.message();
      } else {
        const std::string stderr_path = run.spec.dir + "/stderr.txt";
        const int fd = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0) {
          run.error = stderr_path + ": " + std::strerror(errno);
        } else {
          pid = StartMap(run.spec, log, settings, fd, &run.error);
          close(fd);
        }
      }
      if (pid < 0) {
        ++done;
      } else {
        running.push_back({pid, next});
      }
      ++next;
    }
    if (running.empty()) continue;
    int wait_status = 0;
    const pid_t pid = waitpid(-1, &wait_status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      for (const auto& [lost, i] : running) (*runs)[i].error = "lost track of the child process";
      return;
    }
    const auto it = std::find_if(running.begin(), running.end(),
                                 [pid](const auto& entry) { return entry.first == pid; });
    if (it == running.end()) continue;
    RunResult& run = (*runs)[it->second];
    run.process_wall_s = clocks[it->second].ElapsedSeconds();
    running.erase(it);
    ++done;
    if (const int code = ExitCodeOf(wait_status); code != 0) {
      const std::string line = FirstLine(run.spec.dir + "/stderr.txt");
      run.error = "exit " + std::to_string(code) + (line.empty() ? "" : ": \"" + line + "\"");
    }
    if (!quiet)
      std::printf("%-16s %s in %.2f s\n", run.spec.name.c_str(),
                  run.error.empty() ? "finished" : "FAILED", run.process_wall_s);
  }
}

double Number(const YAML::Node& node) {
  double value = kNaN;
  if (node && node.IsScalar() && YAML::convert<double>::decode(node, value)) return value;
  return kNaN;
}

// A count from report.json; 0 when missing or not a sane number.
int Count(const YAML::Node& node) {
  const double value = Number(node);
  return std::isfinite(value) && std::abs(value) < 2e9 ? static_cast<int>(value) : 0;
}

// Reads RUN/trajectory.tum and RUN/report.json (JSON is YAML); sets error on failure.
void ReadRunOutputs(RunResult* run) {
  if (Status s = ReadTumTrajectory(run->spec.dir + "/trajectory.tum", &run->trajectory); !s.ok()) {
    run->error = s.message();
    return;
  }
  const std::string path = run->spec.dir + "/report.json";
  try {
    const YAML::Node report = YAML::LoadFile(path);
    run->motion = report["motion"] ? report["motion"].as<std::string>() : run->spec.motion;
    run->wall_time_s = Number(report["wall_time_s"]);
    run->ms_mean = Number(report["ms_per_scan"]["mean"]);
    run->ms_median = Number(report["ms_per_scan"]["median"]);
    run->ms_max = Number(report["ms_per_scan"]["max"]);
    run->peak_mib = Number(report["peak_memory_mib"]);
    run->scans_processed = Count(report["scans_processed"]);
    run->keyframes = Count(report["keyframes"]);
    run->loop_closures_accepted = Count(report["loop_closures"]["accepted"]);
    run->loop_closures_rejected = Count(report["loop_closures"]["rejected"]);
  } catch (const YAML::Exception& e) {
    run->error = path + ": " + e.what();
  }
}

// Higher is better for the map under trajectories.png: hybrid, frontend, psm, any other
// method, odometry; then the lower primary error.
bool BetterReference(const RunResult& a, const RunResult& b) {
  const auto rank = [](const std::string& method) {
    if (method == "hybrid") return 0;
    if (method == "frontend") return 1;
    if (method == "psm") return 2;
    return method == "odometry" ? 4 : 3;
  };
  if (rank(a.spec.method) != rank(b.spec.method)) return rank(a.spec.method) < rank(b.spec.method);
  return a.primary_error < b.primary_error;
}

// The table as JSON; the metric objects have the layout of `hslam evaluate --json`.
std::string TableJson(const std::string& log, const std::string& reference_key,
                      const std::string& reference, const std::vector<std::string>& settings,
                      const std::vector<RunResult>& runs, const std::string& map_from, int jobs) {
  const bool relations = reference_key == "relations";
  const evaluation::RelationMetricOptions relation_options;
  const evaluation::TrajectoryMetricOptions trajectory_options;
  JsonWriter json;
  json.BeginObject();
  json.Key("log").Value(log);
  json.Key(reference_key).Value(reference);
  json.Key("jobs").Value(jobs);
  json.Key("map_arguments").BeginArray();
  for (const std::string& argument : settings) json.Value(argument);
  json.EndArray();
  json.Key("map_from").Value(map_from);
  json.Key("runs").BeginArray();
  for (const RunResult& run : runs) {
    json.BeginObject();
    json.Key("name").Value(run.spec.name);
    json.Key("method").Value(run.spec.method);
    json.Key("motion").Value(run.motion.empty() ? run.spec.motion : run.motion);
    json.Key("run_dir").Value(run.spec.dir);
    json.Key("ok").Value(run.error.empty());
    if (!run.error.empty()) json.Key("error").Value(run.error);
    json.Key("process_wall_s").Value(run.process_wall_s);
    json.Key("wall_time_s").Value(run.wall_time_s);
    json.Key("ms_per_scan").BeginObject().Key("mean").Value(run.ms_mean);
    json.Key("median").Value(run.ms_median).Key("max").Value(run.ms_max).EndObject();
    json.Key("peak_memory_mib").Value(run.peak_mib);
    json.Key("scans_processed").Value(run.scans_processed);
    json.Key("keyframes").Value(run.keyframes);
    json.Key("loop_closures").BeginObject().Key("accepted").Value(run.loop_closures_accepted);
    json.Key("rejected").Value(run.loop_closures_rejected).EndObject();
    if (run.error.empty() && relations) {
      json.Key("relations").BeginObject().Key("total").Value(run.relations.relations);
      json.Key("used").Value(run.relations.all.count);
      json.Key("unmatched").Value(run.relations.unmatched).EndObject();
      json.Key("all").BeginObject();
      evaluation::WriteRelationStatistics(run.relations.all, &json);
      json.EndObject();
      json.Key("local").BeginObject().Key("max_span_s").Value(relation_options.local_max_span_s);
      evaluation::WriteRelationStatistics(run.relations.local, &json);
      json.EndObject();
    } else if (run.error.empty()) {
      json.Key("poses").BeginObject().Key("total").Value(run.ate.estimated_poses);
      json.Key("matched").Value(run.ate.estimated_poses - run.ate.unmatched);
      json.Key("unmatched").Value(run.ate.unmatched).EndObject();
      json.Key("ate").BeginObject();
      evaluation::WriteErrorSummary("position_m", run.ate.position_error_m, &json);
      evaluation::WriteErrorSummary("heading_deg", run.ate.heading_error_deg, &json);
      json.EndObject();
      json.Key("rpe").BeginObject().Key("delta_m").Value(trajectory_options.rpe_delta_m);
      evaluation::WriteErrorSummary("translation_m", run.rpe.translation_error_m, &json);
      evaluation::WriteErrorSummary("rotation_deg", run.rpe.rotation_error_deg, &json);
      json.EndObject();
    }
    json.EndObject();
  }
  json.EndArray();
  json.EndObject();
  return json.str();
}

std::string MeanStdCell(const evaluation::MeanStd& value) {
  return Short(value.mean) + " ± " + Short(value.std);
}

// Whether the run's report counts keyframes or loop closures (hybrid, refine).
bool HasBackEnd(const RunResult& run) {
  return run.keyframes + run.loop_closures_accepted + run.loop_closures_rejected > 0;
}

std::string TableMarkdown(const std::string& log, const std::string& reference_key,
                          const std::string& reference, const std::vector<std::string>& settings,
                          const std::vector<RunResult>& runs, const std::string& map_from,
                          int jobs) {
  const bool relations = reference_key == "relations";
  // The back end's columns, when a run has one.
  const bool back_end_columns = std::any_of(runs.begin(), runs.end(), HasBackEnd);
  std::string md = "# hslam compare\n\nLog `" + log + "`, " + reference_key + " `" + reference +
                   "`. " + std::to_string(jobs) +
                   " run(s) at a time: with more than one, times include contention.";
  if (!settings.empty()) {
    std::string joined;
    for (const std::string& argument : settings) joined += (joined.empty() ? "" : " ") + argument;
    md += " Every run: `" + joined + "`.";
  }
  md += "\n\n";
  std::vector<std::string> header = {"method", "motion"};
  if (relations) {
    header.insert(header.end(), {"all: trans m", "all: rot deg", "local ≤ 5 s: trans m",
                                 "local: rot deg", "relations"});
  } else {
    header.insert(header.end(), {"ATE rmse m", "ATE max m", "ATE heading rmse deg",
                                 "RPE 1 m: trans rmse m", "RPE: rot rmse deg"});
  }
  header.insert(header.end(), {"wall s", "ms/scan", "peak MiB"});
  if (back_end_columns) header.insert(header.end(), {"keyframes", "loop closures acc/rej"});
  std::string rule;
  for (const std::string& column : header) {
    md += "| " + column + " ";
    rule += "|---";
  }
  md += "|\n" + rule + "|\n";
  std::string failures;
  for (const RunResult& run : runs) {
    std::vector<std::string> cells = {run.spec.name, run.motion.empty() ? "—" : run.motion};
    if (!run.error.empty()) {
      cells.push_back("failed");
      cells.resize(header.size(), "—");
      failures += "- `" + run.spec.name + "`: " + run.error + "\n";
    } else {
      if (relations) {
        cells.push_back(MeanStdCell(run.relations.all.translation_m));
        cells.push_back(MeanStdCell(run.relations.all.rotation_deg));
        cells.push_back(MeanStdCell(run.relations.local.translation_m));
        cells.push_back(MeanStdCell(run.relations.local.rotation_deg));
        cells.push_back(std::to_string(run.relations.all.count) + " / " +
                        std::to_string(run.relations.relations));
      } else {
        cells.push_back(Short(run.ate.position_error_m.rmse));
        cells.push_back(Short(run.ate.position_error_m.max));
        cells.push_back(Short(run.ate.heading_error_deg.rmse));
        cells.push_back(Short(run.rpe.translation_error_m.rmse));
        cells.push_back(Short(run.rpe.rotation_error_deg.rmse));
      }
      cells.push_back(Format("%.2f", run.wall_time_s));
      cells.push_back(Format("%.3f", run.ms_mean));
      cells.push_back(Format("%.0f", run.peak_mib));
      if (back_end_columns && !HasBackEnd(run)) cells.insert(cells.end(), {"—", "—"});
      if (back_end_columns && HasBackEnd(run)) {
        cells.push_back(std::to_string(run.keyframes));
        cells.push_back(std::to_string(run.loop_closures_accepted) + " / " +
                        std::to_string(run.loop_closures_rejected));
      }
    }
    for (const std::string& cell : cells) md += "| " + cell + " ";
    md += "|\n";
  }
  if (!failures.empty()) md += "\nFailed runs:\n\n" + failures;
  if (!map_from.empty()) md += "\n`trajectories.png`: over the map of `" + map_from + "`.\n";
  return md;
}

// The pose of `trajectory` nearest in time to `time_s` (any distance), or nullptr if empty.
const StampedPose* NearestPose(const Trajectory& trajectory, double time_s) {
  const StampedPose* best = nullptr;
  for (const StampedPose& p : trajectory)
    if (best == nullptr || std::abs(p.time_s - time_s) < std::abs(best->time_s - time_s)) best = &p;
  return best;
}

// Each trajectory moved rigidly so that its first pose lies on the reference's pose at that
// time: runs that start in different frames (laser-only methods start at the origin) share
// the reference map's frame and all start together.
evaluation::PlotTrajectory Anchored(const std::string& label, const cv::Scalar& colour,
                                    const Trajectory& trajectory, const Trajectory& reference) {
  evaluation::PlotTrajectory plot{label, colour, {}};
  if (trajectory.empty()) return plot;
  const StampedPose* first = &*std::min_element(
      trajectory.begin(), trajectory.end(),
      [](const StampedPose& a, const StampedPose& b) { return a.time_s < b.time_s; });
  const StampedPose* anchor = NearestPose(reference, first->time_s);
  const Pose2 T = anchor != nullptr ? anchor->pose * first->pose.Inverse() : Pose2();
  plot.poses.reserve(trajectory.size());
  for (const StampedPose& p : trajectory) plot.poses.push_back(T * p.pose);
  return plot;
}

Status WritePlots(const std::string& out, const std::string& log, const Trajectory* groundtruth,
                  const std::vector<evaluation::Relation>& relations,
                  const std::vector<RunResult>& runs, const RunResult* reference) {
  evaluation::PlotMap map;
  if (reference != nullptr) {
    mapping::MapImage image;
    if (mapping::ReadMapFiles(reference->spec.dir + "/map.yaml", &image).ok()) {
      map.image = image.image;
      map.resolution_m = image.resolution_m;
      map.origin = image.origin;
    }
  }
  const Trajectory empty;
  const Trajectory& frame = reference != nullptr ? reference->trajectory : empty;
  double start_time_s = std::numeric_limits<double>::infinity();
  for (const RunResult& run : runs)
    for (const StampedPose& p : run.trajectory) start_time_s = std::min(start_time_s, p.time_s);

  std::vector<evaluation::PlotTrajectory> trajectories;
  std::vector<evaluation::PlotSeries> series;
  if (groundtruth != nullptr)
    trajectories.push_back(Anchored("ground truth", cv::Scalar(60, 60, 60), *groundtruth, frame));
  const evaluation::TrajectoryMetricOptions trajectory_options;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunResult& run = runs[i];
    if (!run.error.empty()) continue;
    const cv::Scalar colour = evaluation::SeriesColour(static_cast<int>(i));
    trajectories.push_back(Anchored(run.spec.name, colour, run.trajectory, frame));
    if (groundtruth != nullptr) {
      series.push_back(
          {run.spec.name + "  (ATE rmse " + Short(run.ate.position_error_m.rmse) + " m)", colour,
           evaluation::PositionErrorsOverTime(run.trajectory, *groundtruth,
                                              run.ate.T_groundtruth_estimate, start_time_s,
                                              trajectory_options.max_time_difference_s)});
    } else {
      series.push_back(
          {run.spec.name + "  (mean " + Short(run.relations.all.translation_m.mean) + " m)", colour,
           evaluation::RelationErrorsOverTime(run.trajectory, relations, start_time_s)});
    }
  }
  // The log's file name and its folder's: "radish/intel.clf.bz2", "office/log.clf".
  const std::filesystem::path log_path(log);
  const std::string folder = log_path.parent_path().filename().string();
  const std::string log_name = (folder.empty() ? "" : folder + "/") + log_path.filename().string();
  evaluation::TrajectoryPlotOptions trajectory_plot;
  trajectory_plot.title = "Trajectories on " + log_name +
                          (map.image.empty() ? "" : ", over the map of " + reference->spec.name);
  Status status =
      evaluation::WritePng(out + "/trajectories.png",
                           evaluation::RenderTrajectoryPlot(trajectories, map, trajectory_plot));
  if (!status.ok()) return status;
  evaluation::SeriesPlotOptions error_plot;
  error_plot.x_label = groundtruth != nullptr ? "time since the first scan (s)"
                                              : "relation start t1, since the first scan (s)";
  if (groundtruth != nullptr) {
    error_plot.title = "ATE position error over time on " + log_name;
    error_plot.y_label = "position error after SE(2) alignment (m)";
    error_plot.connect_points = true;
  } else {
    error_plot.title = "Translational error per relation on " + log_name;
    error_plot.y_label = "translational error (m)";
  }
  return evaluation::WritePng(out + "/errors.png",
                              evaluation::RenderSeriesPlot(series, error_plot));
}

}  // namespace

int RunCompareCommand(int argc, char** argv) {
  ArgumentParser parser("compare", kSummary);
  parser.AddPositional("LOG", "CARMEN log (plain, .gz or .bz2)");
  parser.AddOption("--relations", "R", "relations file (t1 t2 x y z roll pitch yaw per line)");
  parser.AddOption("--groundtruth", "G.tum", "ground-truth trajectory (TUM format)");
  parser.AddOption("--methods", "LIST", "comma-separated METHOD or METHOD:MOTION entries",
                   std::nullopt, /*required=*/true);
  parser.AddOption("--out", "DIR", "output folder (created if missing)", std::nullopt, true);
  parser.AddOption("--jobs", "N", "runs at a time (default: cores, at most one per method)");
  parser.AddOption("--config", "FILE", "configuration file passed to every run's hslam map");
  parser.AddRepeatedOption("--set", "KEY=VALUE",
                           "configuration override passed to every run's hslam map (repeatable)");
  parser.AddFlag("--quiet", "print nothing but errors");
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;

  if (parser.Has("--relations") == parser.Has("--groundtruth"))
    return ExitCodeFor(Status::InvalidInput(std::string(kPrefix) +
                                            "give exactly one of --relations or --groundtruth"));
  const std::string log = parser.Positional(0);
  const std::string out = parser.Get("--out");
  const bool quiet = parser.Has("--quiet");
  if (Status s = CheckReadableFile(log); !s.ok()) return ExitCodeFor(s);
  std::vector<evaluation::Relation> relations;
  Trajectory groundtruth;
  const bool use_relations = parser.Has("--relations");
  const std::string reference_path = parser.Get(use_relations ? "--relations" : "--groundtruth");
  if (Status s = use_relations ? evaluation::ReadRelations(reference_path, &relations)
                               : ReadTumTrajectory(reference_path, &groundtruth);
      !s.ok())
    return ExitCodeFor(s);
  if (!use_relations && groundtruth.size() < 2)
    return ExitCodeFor(Status::InvalidInput(reference_path + ": fewer than 2 poses"));
  std::vector<MethodSpec> specs;
  if (Status s = ParseMethods(parser.Get("--methods"), out, &specs); !s.ok()) return ExitCodeFor(s);
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (parser.Has("--jobs")) {
    if (Status s = parser.GetInt("--jobs", &jobs); !s.ok()) return ExitCodeFor(s);
    if (jobs < 1) return ExitCodeFor(Status::InvalidInput(std::string(kPrefix) + "--jobs < 1"));
  }
  jobs = std::min(jobs, static_cast<int>(specs.size()));
  std::vector<std::string> settings;
  if (parser.Has("--config")) settings = {"--config", parser.Get("--config")};
  for (const std::string& assignment : parser.GetAll("--set"))
    settings.insert(settings.end(), {"--set", assignment});

  for (const MethodSpec& spec : specs)
    if (Status s = ProbeMethod(spec, settings); !s.ok()) return ExitCodeFor(s);

  std::vector<RunResult> runs(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) runs[i].spec = specs[i];
  RunAll(log, settings, jobs, quiet, &runs);
  std::string unmatched;
  for (RunResult& run : runs) {
    if (run.error.empty()) ReadRunOutputs(&run);
    if (!run.error.empty()) continue;
    if (use_relations) {
      run.relations = evaluation::EvaluateRelations(run.trajectory, relations);
      run.primary_error = run.relations.all.translation_m.mean;
      if (run.relations.all.count == 0) unmatched = run.spec.name;
    } else {
      run.ate = evaluation::ComputeAte(run.trajectory, groundtruth);
      run.rpe = evaluation::ComputeRpe(run.trajectory, groundtruth);
      run.primary_error = run.ate.position_error_m.rmse;
      if (run.ate.estimated_poses - run.ate.unmatched < 2) unmatched = run.spec.name;
    }
  }
  const RunResult* reference = nullptr;
  for (const RunResult& run : runs)
    if (run.error.empty() && (reference == nullptr || BetterReference(run, *reference)))
      reference = &run;
  const std::string map_from = reference != nullptr ? reference->spec.name : "";
  const std::string reference_key = use_relations ? "relations" : "groundtruth";

  const std::string markdown =
      TableMarkdown(log, reference_key, reference_path, settings, runs, map_from, jobs);
  Status status = EnsureDirectory(out);
  if (status.ok()) status = WriteFileAtomically(out + "/table.md", markdown);
  if (status.ok())
    status = WriteFileAtomically(out + "/table.json", TableJson(log, reference_key, reference_path,
                                                                settings, runs, map_from, jobs));
  if (status.ok())
    status =
        WritePlots(out, log, use_relations ? nullptr : &groundtruth, relations, runs, reference);
  if (status.ok()) {
    HtmlReport html;
    html.title = "hslam compare: " + log;
    html.subtitle = "scored against " + reference_path;
    html.tables.push_back({"", RowsOfMarkdownTable(markdown)});
    html.images = {{"trajectories over the map of " + map_from, out + "/trajectories.png"},
                   {"error over time", out + "/errors.png"}};
    status = WriteHtmlReport(out + "/report.html", html);
  }
  if (!status.ok()) return ExitCodeFor(status);
  if (!quiet) {
    std::cout << "\n" << markdown.substr(markdown.find("| method")) << "\n";
    std::cout << "wrote " << out
              << "/{table.md, table.json, trajectories.png, errors.png, report.html}\n";
  }
  int exit_code = 0;
  for (const RunResult& run : runs) {
    if (run.error.empty()) continue;
    std::cerr << kPrefix << "run " << run.spec.name << " failed: " << run.error << "\n";
    exit_code = 1;
  }
  if (exit_code == 0 && !unmatched.empty()) {
    std::cerr << kPrefix << "the trajectory of " << unmatched << " matches none of "
              << reference_path << " (wrong file for this log?)\n";
    return 2;
  }
  return exit_code;
}

}  // namespace hslam::apps
