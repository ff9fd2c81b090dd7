#include "apps/interrupt.h"

#include <csignal>

namespace hslam::apps {
namespace {

// Lock-free on every platform Debian supports, hence safe to use from a handler.
std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signal{0};
std::atomic<pid_t> g_children[InterruptFlag::kMaxChildren];
static_assert(std::atomic<bool>::is_always_lock_free);
static_assert(std::atomic<int>::is_always_lock_free);
static_assert(std::atomic<pid_t>::is_always_lock_free);

struct sigaction g_previous_int;
struct sigaction g_previous_term;

// Only async-signal-safe steps: atomic stores and loads, kill(2). The flag is set before
// the children are read, and a child is registered before the flag is read (sequentially
// consistent order), so every child is signalled by the handler or by RegisterChild.
extern "C" void OnSignal(int signal_number) {
  int none = 0;
  g_signal.compare_exchange_strong(none, signal_number);
  g_interrupted.store(true);
  for (std::atomic<pid_t>& child : g_children)
    if (const pid_t pid = child.load(); pid > 0) kill(pid, signal_number);
}

}  // namespace

InterruptFlag::InterruptFlag() {
  g_interrupted.store(false);
  g_signal.store(0);
  for (std::atomic<pid_t>& child : g_children) child.store(0);
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  // Not SA_RESETHAND: the handler stays for every further signal.
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
  // A parent may have left them blocked: the run could not be stopped, and a signal that
  // came before this point would wait unseen. Pending, it arrives now.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigprocmask(SIG_UNBLOCK, &signals, nullptr);
}

InterruptFlag::~InterruptFlag() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

const std::atomic<bool>* InterruptFlag::flag() const { return &g_interrupted; }

int InterruptFlag::signal_number() const { return g_signal.load(); }

bool InterruptFlag::RegisterChild(pid_t pid) {
  for (std::atomic<pid_t>& child : g_children) {
    pid_t free_slot = 0;
    if (!child.compare_exchange_strong(free_slot, pid)) continue;
    if (g_interrupted.load()) kill(pid, g_signal.load());
    return true;
  }
  return false;
}

void InterruptFlag::UnregisterChild(pid_t pid) {
  for (std::atomic<pid_t>& child : g_children) {
    pid_t registered = pid;
    if (child.compare_exchange_strong(registered, 0)) return;
  }
}

}  // namespace hslam::apps
