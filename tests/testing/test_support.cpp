#include "tests/testing/test_support.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace hslam::testing {

std::string DataDir() {
  const char* env = std::getenv("HSLAM_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return HSLAM_DEFAULT_DATA_DIR;
}

bool RunningUnderCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

::testing::AssertionResult RequireDataFile(const std::string& relative, std::string* path) {
  *path = DataDir() + "/" + relative;
  if (std::filesystem::is_regular_file(*path)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "missing data file " << *path;
}

TemporaryDirectory::TemporaryDirectory() {
  std::string pattern = (std::filesystem::temp_directory_path() / "hslam-test-XXXXXX").string();
  char* made = ::mkdtemp(pattern.data());
  if (made == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = made;
}

TemporaryDirectory::~TemporaryDirectory() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

void WriteTextFile(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string HslamBinary() { return HSLAM_BINARY_PATH; }

int RunHslam(const std::string& arguments, std::string* out, std::string* err) {
  TemporaryDirectory capture;
  const std::string out_path = capture.File("stdout");
  const std::string err_path = capture.File("stderr");
  const std::string command =
      HslamBinary() + " " + arguments + " >" + out_path + " 2>" + err_path + " </dev/null";
  const int raw = std::system(command.c_str());
  if (out != nullptr) *out = ReadTextFile(out_path);
  if (err != nullptr) *err = ReadTextFile(err_path);
  if (raw == -1) return -1;
  if (WIFSIGNALED(raw)) return 128 + WTERMSIG(raw);
  return WEXITSTATUS(raw);
}

void StartWithAPendingSigint() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigprocmask(SIG_BLOCK, &signals, nullptr);
  raise(SIGINT);
}

pid_t StartHslam(const std::vector<std::string>& arguments, const std::string& stderr_path,
                 void (*before_exec)()) {
  const std::string binary = HslamBinary();
  std::vector<char*> argv = {const_cast<char*>(binary.c_str())};
  for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> environment = {"HSLAM_PROGRESS_INTERVAL_S=0"};
  for (char** e = environ; *e != nullptr; ++e)
    if (std::string(*e).rfind("HSLAM_PROGRESS_INTERVAL_S=", 0) != 0) environment.push_back(*e);
  std::vector<char*> envp;
  for (std::string& e : environment) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int in = open("/dev/null", O_RDWR);
    const int err = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || err < 0) _exit(126);
    dup2(in, 0);
    dup2(in, 1);
    dup2(err, 2);
    if (before_exec != nullptr) before_exec();
    execve(binary.c_str(), argv.data(), envp.data());
    _exit(127);
  }
  return pid;
}

bool WaitUntil(pid_t pid, const std::function<bool()>& ready) {
  while (!ready()) {
    siginfo_t info = {};
    if (waitid(P_PID, pid, &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid == pid)
      return ready();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

int WaitForExit(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WEXITSTATUS(status);
}

std::vector<pid_t> ChildrenOf(pid_t pid) {
  std::vector<pid_t> children;
  std::error_code ignored;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ignored)) {
    const std::string stat = ReadTextFile(entry.path().string() + "/stat");
    // "pid (comm) state ppid ...": comm may hold spaces, so read after its last ')'.
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(stat.substr(close + 1));
    std::string state;
    long parent = 0;
    fields >> state >> parent;
    if (parent == pid && state != "Z") children.push_back(std::stoi(entry.path().filename()));
  }
  return children;
}

::testing::AssertionResult PoseNear(const Pose2& actual, const Pose2& expected, double xy_tol_m,
                                    double yaw_tol_rad) {
  const double dxy = std::hypot(actual.x - expected.x, actual.y - expected.y);
  const double dyaw = std::abs(WrapAngle(actual.yaw - expected.yaw));
  if (dxy <= xy_tol_m && dyaw <= yaw_tol_rad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "pose " << actual << " vs expected " << expected << ": |dxy| = " << dxy << " m (tol "
         << xy_tol_m << "), |dyaw| = " << dyaw << " rad (tol " << yaw_tol_rad << ")";
}

double CorridorRange(double x, double angle) {
  double r = 50.0;
  if (std::sin(angle) > 1e-6) r = std::min(r, 2.0 / std::sin(angle));
  if (std::sin(angle) < -1e-6) r = std::min(r, -2.0 / std::sin(angle));
  if (std::cos(angle) > 1e-6) r = std::min(r, (10.0 - x) / std::cos(angle));
  return r;
}

std::string CorridorLog(int scans) {
  std::string text;
  for (int i = 0; i < scans; ++i) {
    const double x = 1.0 + 0.05 * i;
    const std::string t = std::to_string(10.0 + 0.1 * i);
    const std::string pose = std::to_string(x) + " 2 0";
    text += "ODOM " + pose + " 0.5 0 0 " + t + " h " + t + "\n";
    text += "FLASER 181";
    for (int b = 0; b <= 180; ++b)
      text += " " + std::to_string(CorridorRange(x, -M_PI / 2 + b * M_PI / 180));
    text += " " + pose + " " + pose + " " + t + " h " + t + "\n";
  }
  return text;
}

double JsonNumber(const std::string& json, const std::vector<std::string>& path, size_t from) {
  size_t at = from;
  for (const std::string& key : path) {
    at = json.find("\"" + key + "\":", at);
    if (at == std::string::npos) return std::nan("");
    at += key.size() + 3;
  }
  return std::strtod(json.c_str() + at, nullptr);
}

}  // namespace hslam::testing
