#ifndef HSLAM_CORE_RESOURCE_USAGE_H_
#define HSLAM_CORE_RESOURCE_USAGE_H_

#include <chrono>
#include <vector>

namespace hslam {

// Peak resident memory of this process so far, in MiB (getrusage).
double PeakRssMiB();

// Wall-clock stopwatch.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double ElapsedSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  double ElapsedMs() const { return 1e3 * ElapsedSeconds(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Mean, median and max of a set of durations (ms); zeros when empty.
struct TimingSummary {
  int count = 0;
  double mean_ms = 0.0;
  double median_ms = 0.0;
  double max_ms = 0.0;
  double total_ms = 0.0;
  // Means over the first and the last tenth of the durations (in the given order): a run
  // that slows down over time shows it here.
  double first_tenth_mean_ms = 0.0;
  double last_tenth_mean_ms = 0.0;
};
TimingSummary Summarize(std::vector<double> durations_ms);

}  // namespace hslam

#endif  // HSLAM_CORE_RESOURCE_USAGE_H_
