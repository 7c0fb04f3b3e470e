// SIGINT (Ctrl-C) and SIGTERM for long commands. The first signal only sets a flag, which the
// render loop reads through its cancellation callback, so the command stops after the current
// submission and still writes what it has. The same signal delivered twice within a second (as
// `timeout -s INT` does: to the child, then to its group) is one request. A later signal ends the
// process at once, by that signal, except while a file is being written: then it ends the process
// as soon as the file is complete, so no write is ever cut short.
//
// Exit statuses (docs/ROBUSTNESS.md, "Interrupting and long renders"): a command that was
// interrupted and wrote what it had exits normally with 128 + the signal (130, 143); one that ends
// without writing (a second Ctrl-C, or an interrupt before the first sample) dies of the signal
// itself, which a parent sees as killed (WIFSIGNALED; a negative return code in Python).
#pragma once

#include <functional>

namespace procsdf::cli {

// Installs the handlers for SIGINT and SIGTERM. Call once per command.
void install_interrupt_handlers();
// The signal that arrived first (SIGINT or SIGTERM), or 0 while none has.
int interrupt_signal();
// The exit status for an interrupted command that wrote what it had: 128 + the signal.
int interrupted_exit_status();
// Ends the process now by the first signal (its default action), without writing anything or
// running destructors: for an interrupt that leaves nothing to write, or work that cannot stop.
[[noreturn]] void die_of_interrupt();

// While one lives, a later signal waits for the file being written: it ends the process when the
// guard goes, after the write is complete.
class WritingFiles {
 public:
  WritingFiles();
  ~WritingFiles();
  WritingFiles(const WritingFiles&) = delete;
  WritingFiles& operator=(const WritingFiles&) = delete;
};

// Runs `work` on a thread of its own and waits for it, looking for an interrupt every 20 ms:
// work that cannot be cut short (a pipeline compile of tens of seconds) then does not hold up
// Ctrl-C. Returns true once the work is done, or false when an interrupt came first: the work is
// then abandoned, still running on what it captured, and the caller must end the process at once
// (die_of_interrupt) rather than return.
bool run_until_interrupted(const std::function<void()>& work);

}  // namespace procsdf::cli
