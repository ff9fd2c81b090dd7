#ifndef HSLAM_APPS_INTERRUPT_H_
#define HSLAM_APPS_INTERRUPT_H_

#include <atomic>

namespace hslam::apps {

// Ctrl-C (SIGINT) and SIGTERM during a long run: the first one sets the flag that the
// processing loops poll, so the command can write what it has (marked partial); the
// handler then resets itself, and a second signal ends the process at once.
class InterruptFlag {
 public:
  // Installs the handlers; one instance per process at a time.
  InterruptFlag();
  // Restores the previous handlers.
  ~InterruptFlag();
  InterruptFlag(const InterruptFlag&) = delete;
  InterruptFlag& operator=(const InterruptFlag&) = delete;

  const std::atomic<bool>* flag() const;
  bool raised() const { return flag()->load(std::memory_order_relaxed); }
};

// Exit code of a command stopped by a signal after writing partial outputs (the shell's
// 128 + SIGINT convention).
constexpr int kInterruptedExitCode = 130;

}  // namespace hslam::apps

#endif  // HSLAM_APPS_INTERRUPT_H_
