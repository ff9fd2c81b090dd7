// hslam compare's child processes: each method is offered to `hslam map` itself first,
// so a new method needs no change here; then the runs go a few at a time.
#include "apps/compare_runs.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <utility>

#include "core/file_io.h"
#include "core/resource_usage.h"

extern char** environ;

namespace hslam::apps::compare {
namespace {

// A log path no process can create: the map command, offered it, checks its method and
// motion options and then fails on this path, so that failure means "method accepted".
constexpr const char* kProbeLog = "/proc/self/hslam-compare-probe-no-such-log.clf";

bool ValidName(const std::string& text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
  });
}

// Starts `hslam map LOG --out RUN --method M [--motion X] SETTINGS --quiet` (this binary),
// its stderr on `stderr_fd`; `settings` are the --config and --set arguments every run
// gets. Returns the pid, or -1 with the reason in *why.
pid_t StartMap(const MethodSpec& spec, const std::string& log,
               const std::vector<std::string>& settings, int stderr_fd, std::string* why) {
  std::vector<std::string> args = {"hslam",       "map",      log,        "--out",
                                   spec.work_dir, "--method", spec.method};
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

}  // namespace

Status ParseMethods(const std::string& list, const std::string& out, const std::string& staging,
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
    spec.work_dir = staging + "/runs/" + dir_name;
    specs->push_back(spec);
  }
  return Status::Ok();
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

// Runs every method, at most `jobs` at once; fills error, partial and process_wall_s.
void RunAll(const std::string& log, const std::vector<std::string>& settings, int jobs, bool quiet,
            InterruptFlag* interrupt, std::vector<RunResult>* runs) {
  std::vector<std::pair<pid_t, std::size_t>> running;
  std::vector<Stopwatch> clocks(runs->size());
  std::size_t next = 0, done = 0;
  // The child's stderr, beside its folder until it ends: the run replaces its folder.
  const auto stderr_path = [](const RunResult& run) {
    const std::filesystem::path dir(run.spec.work_dir);
    return (dir.parent_path() / ("." + dir.filename().string() + ".stderr.txt")).string();
  };
  while (done < runs->size()) {
    while (next < runs->size() && static_cast<int>(running.size()) < jobs) {
      RunResult& run = (*runs)[next];
      ++next;
      if (interrupt->raised()) {
        run.error = "not run (interrupted)";
        run.partial = true;
        ++done;
        continue;
      }
      clocks[next - 1] = Stopwatch();
      pid_t pid = -1;
      const std::string runs_dir = std::filesystem::path(run.spec.work_dir).parent_path().string();
      if (const Status s = EnsureDirectory(runs_dir); !s.ok()) {
        run.error = s.message();
      } else {
        const int fd = open(stderr_path(run).c_str(),
                            O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
        if (fd < 0) {
          run.error = stderr_path(run) + ": " + std::strerror(errno);
        } else {
          pid = StartMap(run.spec, log, settings, fd, &run.error);
          close(fd);
        }
      }
      if (pid < 0) {
        ++done;
        continue;
      }
      // Past its kMaxChildren slots the flag cannot pass a signal on: the loop does.
      if (!interrupt->RegisterChild(pid) && interrupt->raised())
        kill(pid, interrupt->signal_number());
      running.push_back({pid, next - 1});
    }
    if (running.empty()) continue;
    // Find the child that ended without reaping it, so that its pid, still taken, cannot
    // be signalled by mistake once unregistered.
    siginfo_t info = {};
    if (waitid(P_ALL, 0, &info, WEXITED | WNOWAIT) != 0) {
      if (errno == EINTR) continue;
      for (const auto& [lost, i] : running) (*runs)[i].error = "lost track of the child process";
      return;
    }
    const pid_t pid = info.si_pid;
    interrupt->UnregisterChild(pid);
    int wait_status = 0;
    while (waitpid(pid, &wait_status, 0) < 0 && errno == EINTR) {
    }
    const auto it = std::find_if(running.begin(), running.end(),
                                 [pid](const auto& entry) { return entry.first == pid; });
    if (it == running.end()) continue;
    RunResult& run = (*runs)[it->second];
    run.process_wall_s = clocks[it->second].ElapsedSeconds();
    running.erase(it);
    ++done;
    const int code = ExitCodeOf(wait_status);
    // A run the signal stopped wrote partial outputs, or none when it came early.
    run.partial = interrupt->raised() && (code == 128 + SIGINT || code == 128 + SIGTERM);
    if (code != 0 && !run.partial) {
      const std::string line = FirstLine(stderr_path(run));
      run.error = "exit " + std::to_string(code) + (line.empty() ? "" : ": \"" + line + "\"");
    } else if (run.partial && !std::filesystem::exists(run.spec.work_dir + "/trajectory.tum")) {
      run.error = "interrupted before it wrote anything";
    }
    std::error_code ignored;
    std::filesystem::create_directories(run.spec.work_dir, ignored);
    std::filesystem::rename(stderr_path(run), run.spec.work_dir + "/stderr.txt", ignored);
    if (!quiet)
      std::printf("%-16s %s in %.2f s\n", run.spec.name.c_str(),
                  !run.error.empty() ? "FAILED"
                  : run.partial      ? "interrupted"
                                     : "finished",
                  run.process_wall_s);
  }
}

// Reads RUN/trajectory.tum and RUN/report.json (JSON is YAML); sets error on failure.
void ReadRunOutputs(RunResult* run) {
  if (Status s = ReadTumTrajectory(run->spec.work_dir + "/trajectory.tum", &run->trajectory);
      !s.ok()) {
    run->error = s.message();
    return;
  }
  const std::string path = run->spec.work_dir + "/report.json";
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

}  // namespace hslam::apps::compare
