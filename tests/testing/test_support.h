#ifndef HSLAM_TESTS_TESTING_TEST_SUPPORT_H_
#define HSLAM_TESTS_TESTING_TEST_SUPPORT_H_

#include <gtest/gtest.h>
#include <sys/types.h>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "core/pose2.h"

namespace hslam::testing {

// The shared data folder: $HSLAM_DATA_DIR, else ../shared/data beside the repository.
std::string DataDir();
// Path of a file under DataDir(); when it is missing the test is skipped, except under
// CI (CI=true), where it fails: a data test never skips silently in CI.
// Use as: std::string path; ASSERT_TRUE(RequireDataFile("radish/intel.clf.bz2", &path));
::testing::AssertionResult RequireDataFile(const std::string& relative, std::string* path);
#define HSLAM_REQUIRE_DATA(relative, path_var)                                     \
  std::string path_var;                                                            \
  if (!::hslam::testing::RequireDataFile(relative, &path_var)) {                   \
    if (::hslam::testing::RunningUnderCi()) FAIL() << "missing data " << relative; \
    GTEST_SKIP() << "missing data " << relative;                                   \
  }
bool RunningUnderCi();

// A fresh empty folder for one test, removed when the object dies.
class TemporaryDirectory {
 public:
  TemporaryDirectory();
  ~TemporaryDirectory();
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Writes `content` to `path` (test fixtures).
void WriteTextFile(const std::string& path, const std::string& content);
std::string ReadTextFile(const std::string& path);

// A robot driving along x (from x = 1 m, 5 cm a scan, 10 Hz from t = 10 s) through a
// 10 m x 4 m box, scanning its walls: the range along `angle` from (x, 2) to the walls at
// y = 0, y = 4 and x = 10 (50 m where none is hit), and a CARMEN log of such scans as
// FLASER lines with ODOM.
double CorridorRange(double x, double angle);
std::string CorridorLog(int scans);

// The built hslam binary, and a way to run it: returns the exit code, fills stdout/stderr.
std::string HslamBinary();
int RunHslam(const std::string& arguments, std::string* out = nullptr, std::string* err = nullptr);

// Starts the hslam binary with `arguments` (stdin and stdout /dev/null, stderr to
// `stderr_path`, progress lines at every update) and returns its pid. `before_exec` runs in
// the child just before exec (resource limits, signal dispositions); it must only make
// async-signal-safe calls.
pid_t StartHslam(const std::vector<std::string>& arguments, const std::string& stderr_path,
                 void (*before_exec)() = nullptr);
// A before_exec for StartHslam: a SIGINT pending (blocked, raised) when hslam starts, so it
// arrives as the handler is installed: deterministically before the first scan.
void StartWithAPendingSigint();
// Waits until `ready()` holds (true) or the process `pid` (not reaped) has ended (false),
// looking every few milliseconds: never a time limit, which a slow machine could miss.
bool WaitUntil(pid_t pid, const std::function<bool()>& ready);
// Waits for `pid` to end; the exit code, or 128 + the signal that killed it.
int WaitForExit(pid_t pid);
// The numbers of `pid`'s running child processes (from /proc).
std::vector<pid_t> ChildrenOf(pid_t pid);

// The number after `"key": ` following each of `path`'s keys in turn, searching from
// `from` (enough for the fixed layouts hslam writes); NaN when a key is missing.
double JsonNumber(const std::string& json, const std::vector<std::string>& path, size_t from = 0);

// Pose comparison that prints both poses on failure.
::testing::AssertionResult PoseNear(const Pose2& actual, const Pose2& expected, double xy_tol_m,
                                    double yaw_tol_rad);

}  // namespace hslam::testing

#endif  // HSLAM_TESTS_TESTING_TEST_SUPPORT_H_
