// The one-shot interrupt handlers (see interrupt.h). The handler does nothing but store into a
// lock-free atomic, which is all that is async-signal-safe here; every reaction happens on the
// command's own thread when it next asks.
#include "interrupt.h"

#include <atomic>
#include <csignal>

namespace procsdf::cli {
namespace {

std::atomic<int> first_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_interrupt(int signal) {
  int none = 0;
  first_signal.compare_exchange_strong(none, signal);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  // One-shot: the handler reverts to the default action as it runs, so a second Ctrl-C ends the
  // process at once. SA_RESTART: a system call the signal interrupts (a fence wait, a write)
  // carries on instead of failing with EINTR.
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int interrupt_signal() { return first_signal.load(); }

int interrupted_exit_status() { return 128 + interrupt_signal(); }

}  // namespace procsdf::cli
