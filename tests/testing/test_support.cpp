#include "tests/testing/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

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
