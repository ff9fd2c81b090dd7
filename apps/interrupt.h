#ifndef HSLAM_APPS_INTERRUPT_H_
#define HSLAM_APPS_INTERRUPT_H_

#include <sys/types.h>

#include <atomic>

namespace hslam::apps {

// Ctrl-C (SIGINT) and SIGTERM during a long run: the signal sets the flag that the
// processing loops poll, so the command can write what it has (marked partial). The
// handler stays installed: `timeout` signals the child and then its whole group, and a
// terminal's Ctrl-C reaches every process of the group, so a second or tenth signal must
// not end the process before its partial outputs are written. System calls interrupted by
// the signal are restarted (SA_RESTART).
class InterruptFlag {
 public:
  // Installs the handlers and unblocks both signals (one already pending, e.g. sent
  // before the process could handle it, then raises the flag at once); one instance per
  // process at a time.
  InterruptFlag();
  // Restores the previous handlers.
  ~InterruptFlag();
  InterruptFlag(const InterruptFlag&) = delete;
  InterruptFlag& operator=(const InterruptFlag&) = delete;

  const std::atomic<bool>* flag() const;
  bool raised() const { return flag()->load(std::memory_order_relaxed); }
  // The first signal received (0 before any).
  int signal_number() const;
  // The exit code of a command it stopped: 128 + the signal (the shell's convention:
  // 130 for SIGINT, 143 for SIGTERM).
  int exit_code() const { return 128 + signal_number(); }

  // hslam compare's child processes: every signal is passed on to each registered child,
  // from the handler itself, so a child started at any moment gets it. RegisterChild
  // sends it at once when a signal came before the child was registered. At most
  // kMaxChildren at a time (false beyond that: the caller then signals that child itself).
  static constexpr int kMaxChildren = 64;
  bool RegisterChild(pid_t pid);
  void UnregisterChild(pid_t pid);
};

}  // namespace hslam::apps

#endif  // HSLAM_APPS_INTERRUPT_H_
