#include "core/resource_usage.h"

#include <sys/resource.h>

#include <algorithm>
#include <numeric>

namespace hslam {

double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux reports KiB
}

TimingSummary Summarize(std::vector<double> durations_ms) {
  TimingSummary summary;
  if (durations_ms.empty()) return summary;
  summary.count = static_cast<int>(durations_ms.size());
  summary.total_ms = std::accumulate(durations_ms.begin(), durations_ms.end(), 0.0);
  summary.mean_ms = summary.total_ms / summary.count;
  // Before the reordering below: the first and last tenth in time order.
  const int tenth = std::max(1, summary.count / 10);
  summary.first_tenth_mean_ms =
      std::accumulate(durations_ms.begin(), durations_ms.begin() + tenth, 0.0) / tenth;
  summary.last_tenth_mean_ms =
      std::accumulate(durations_ms.end() - tenth, durations_ms.end(), 0.0) / tenth;
  const auto middle = durations_ms.begin() + summary.count / 2;
  std::nth_element(durations_ms.begin(), middle, durations_ms.end());
  summary.median_ms = *middle;
  summary.max_ms = *std::max_element(durations_ms.begin(), durations_ms.end());
  return summary;
}

}  // namespace hslam
