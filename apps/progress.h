#ifndef HSLAM_APPS_PROGRESS_H_
#define HSLAM_APPS_PROGRESS_H_

#include <chrono>
#include <functional>
#include <string>

namespace hslam::apps {

enum class Verbosity { kQuiet, kNormal, kVerbose };

// Progress and info lines of a long command on stderr. On a terminal: one progress bar
// line (done/total, items per second, ETA), redrawn at most 5 times a second. Otherwise
// (a file, a pipe): a plain line every 10 s, "hslam map: 5000/13631 scans (36 %), 812
// scans/s, ETA 11 s"; the environment variable HSLAM_PROGRESS_INTERVAL_S (seconds, >= 0)
// changes that interval. Quiet: nothing at all. Info lines appear only when verbose.
class ProgressReporter {
 public:
  // `label` starts every line ("hslam map"), `unit` names the items ("scans").
  ProgressReporter(std::string label, std::string unit, Verbosity verbosity);
  // Clears the bar (Finish).
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // Starts the clock of the rate and ETA (construction starts it too).
  void Start();
  // `done` of `total` items are finished; prints when the interval has passed. Cheap
  // enough to call once per item (one clock read).
  void Update(int done, int total);
  // Removes the bar from the terminal; the next output starts on a clean line.
  void Finish();
  // "label: line" on stderr, when verbose.
  void Info(const std::string& line);

  // Update as a RunControls::progress callback; empty when quiet.
  std::function<void(int, int)> callback() const {
    return verbosity_ == Verbosity::kQuiet ? std::function<void(int, int)>() : callback_;
  }
  bool verbose() const { return verbosity_ == Verbosity::kVerbose; }

 private:
  using Clock = std::chrono::steady_clock;
  std::string Line(int done, int total, double elapsed_s) const;

  const std::string label_;
  const std::string unit_;
  const Verbosity verbosity_;
  const bool terminal_;
  double interval_s_;
  Clock::time_point start_;
  Clock::time_point last_print_;
  bool bar_drawn_ = false;
  std::function<void(int, int)> callback_;
};

}  // namespace hslam::apps

#endif  // HSLAM_APPS_PROGRESS_H_
