// Cooperative interruption: one process-wide request to stop, which the CLI's SIGINT and
// SIGTERM handlers set (cli/interrupt.cpp installs them) and which the long loops of every
// layer poll (ingest per episode and per pose batch, learn per model). A loop that sees it
// throws Error(Interrupted); the transactions on the way out roll back what was not
// committed. Nothing here installs a handler: in a process that never sets the request
// (the Prolog foreign library, the tests) a check is one relaxed atomic load.
#pragma once

#include <string>

namespace placekb {

// The signal that asked the process to stop, or 0.
int interrupt_signal() noexcept;
inline bool interrupted() noexcept {
  return interrupt_signal() != 0;
}
// Records a request to stop (async-signal-safe: callable from a signal handler). The first
// request wins; 0 clears it (for tests).
void request_interrupt(int sig) noexcept;
// Throws Error(Kind::Interrupted, "interrupted by SIGINT") once a stop was requested.
void check_interrupt();
// "SIGINT", "SIGTERM", else "signal N".
std::string signal_name(int sig);

}  // namespace placekb
