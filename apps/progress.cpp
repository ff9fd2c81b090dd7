#include "apps/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace hslam::apps {
namespace {

constexpr double kTerminalInterval_s = 0.2;  // at most 5 redraws a second
constexpr double kLineInterval_s = 10.0;
constexpr int kBarWidth = 24;

bool StderrIsTerminal() {
  const char* term = std::getenv("TERM");
  return isatty(STDERR_FILENO) == 1 && (term == nullptr || std::strcmp(term, "dumb") != 0);
}

// HSLAM_PROGRESS_INTERVAL_S if set to a number >= 0, else the default.
double LineInterval() {
  const char* text = std::getenv("HSLAM_PROGRESS_INTERVAL_S");
  if (text == nullptr || *text == '\0') return kLineInterval_s;
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  return (*end == '\0' && value >= 0.0) ? value : kLineInterval_s;
}

std::string Duration(double seconds) {
  char buffer[32];
  const long s = static_cast<long>(seconds + 0.5);
  if (s < 120)
    std::snprintf(buffer, sizeof(buffer), "%ld s", s);
  else
    std::snprintf(buffer, sizeof(buffer), "%ld min %02ld s", s / 60, s % 60);
  return buffer;
}

}  // namespace

ProgressReporter::ProgressReporter(std::string label, std::string unit, Verbosity verbosity)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      verbosity_(verbosity),
      terminal_(StderrIsTerminal()),
      interval_s_(terminal_ ? kTerminalInterval_s : LineInterval()),
      callback_([this](int done, int total) { Update(done, total); }) {
  Start();
}

ProgressReporter::~ProgressReporter() { Finish(); }

void ProgressReporter::Start() { start_ = last_print_ = Clock::now(); }

std::string ProgressReporter::Line(int done, int total, double elapsed_s) const {
  const double share = total > 0 ? static_cast<double>(done) / total : 0.0;
  const double rate = elapsed_s > 0.0 ? done / elapsed_s : 0.0;
  char numbers[160];
  std::snprintf(numbers, sizeof(numbers), "%d/%d %s (%d %%), %.0f %s/s, ETA %s", done, total,
                unit_.c_str(), static_cast<int>(100.0 * share), rate, unit_.c_str(),
                rate > 0.0 ? Duration((total - done) / rate).c_str() : "?");
  if (!terminal_) return label_ + ": " + numbers;
  const int filled = static_cast<int>(kBarWidth * share);
  return label_ + " [" + std::string(filled, '#') + std::string(kBarWidth - filled, '.') + "] " +
         numbers;
}

void ProgressReporter::Update(int done, int total) {
  if (verbosity_ == Verbosity::kQuiet) return;
  const Clock::time_point now = Clock::now();
  if (std::chrono::duration<double>(now - last_print_).count() < interval_s_) return;
  last_print_ = now;
  const std::string line = Line(done, total, std::chrono::duration<double>(now - start_).count());
  if (terminal_) {
    // \r back to the line start, \033[K clears what a longer previous line left.
    std::fprintf(stderr, "\r%s\033[K", line.c_str());
    bar_drawn_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void ProgressReporter::Finish() {
  if (!bar_drawn_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  bar_drawn_ = false;
}

void ProgressReporter::Info(const std::string& line) {
  if (verbosity_ != Verbosity::kVerbose) return;
  Finish();
  std::fprintf(stderr, "%s: %s\n", label_.c_str(), line.c_str());
}

}  // namespace hslam::apps
