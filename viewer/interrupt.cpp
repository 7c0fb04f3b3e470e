// The interrupt handlers (see interrupt.h). The handler does nothing but read a clock and store
// into lock-free atomics, which is all that is async-signal-safe here, or end the process by
// re-raising the signal under its default action; every other reaction happens on the command's
// own thread when it next asks.
#include "interrupt.h"

#include <pthread.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <memory>
#include <mutex>
#include <thread>

namespace procsdf::cli {
namespace {

// One request delivered twice arrives within microseconds; a person's second Ctrl-C, after
// seeing the first do nothing visible, comes much later.
constexpr long long kSameRequestNs = 1'000'000'000;

std::atomic<int> first_signal{0};
std::atomic<long long> first_signal_ns{0};
std::atomic<int> files_being_written{0};
std::atomic<int> deferred_signal{0};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<long long>::is_always_lock_free);

long long monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);  // async-signal-safe (POSIX.1-2008)
  return (long long)t.tv_sec * 1'000'000'000 + t.tv_nsec;
}

[[noreturn]] void die_of(int signal) {
  std::signal(signal, SIG_DFL);
  // Inside the handler the signal is blocked: unblock it, or the raise would wait for the return.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, signal);
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  std::raise(signal);
  std::_Exit(128 + signal);  // not reached
}

extern "C" void on_interrupt(int signal) {
  int none = 0;
  if (first_signal.compare_exchange_strong(none, signal)) {
    first_signal_ns.store(monotonic_ns());
    return;
  }
  if (monotonic_ns() - first_signal_ns.load() < kSameRequestNs) return;
  if (files_being_written.load() > 0) {
    deferred_signal.store(signal);
    return;
  }
  die_of(signal);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  // Both signals are blocked while the handler runs, so two handlers never interleave.
  sigemptyset(&action.sa_mask);
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  // SA_RESTART: a system call the signal interrupts (a fence wait, a write) carries on instead of
  // failing with EINTR.
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int interrupt_signal() { return first_signal.load(); }

int interrupted_exit_status() { return 128 + interrupt_signal(); }

void die_of_interrupt() { die_of(interrupt_signal() != 0 ? interrupt_signal() : SIGINT); }

WritingFiles::WritingFiles() { ++files_being_written; }

WritingFiles::~WritingFiles() {
  if (--files_being_written == 0)
    if (const int signal = deferred_signal.load(); signal != 0) die_of(signal);
}

bool run_until_interrupted(const std::function<void()>& work) {
  struct Shared {
    std::mutex mutex;
    std::condition_variable done_cv;
    bool done = false;
  };
  auto shared = std::make_shared<Shared>();
  // Detached: an abandoned compile cannot be joined, and the process ends while it runs.
  std::thread([shared, work] {
    work();
    std::lock_guard lock(shared->mutex);
    shared->done = true;
    shared->done_cv.notify_all();
  }).detach();
  std::unique_lock lock(shared->mutex);
  while (!shared->done) {
    if (interrupt_signal() != 0) return false;
    shared->done_cv.wait_for(lock, std::chrono::milliseconds(20));
  }
  return true;
}

}  // namespace procsdf::cli
