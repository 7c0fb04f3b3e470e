// Ctrl-C (SIGINT) and SIGTERM for long commands: the first one only sets a flag, which the render
// loop reads through its cancellation callback, so the command stops after the current
// submission and still writes what it has; the second one exits at once (the handler is
// installed one-shot, so the second signal meets the default action).
#pragma once

namespace procsdf::cli {

// Installs the handlers for SIGINT and SIGTERM (one-shot, SA_RESETHAND). Call once per command.
void install_interrupt_handlers();
// The signal that arrived first (SIGINT or SIGTERM), or 0 while none has.
int interrupt_signal();
// The exit status for an interrupted command: 128 + the signal (130 for Ctrl-C), as a shell
// reports a command a signal ended.
int interrupted_exit_status();

}  // namespace procsdf::cli
