#include "base/interrupt.h"

#include <fmt/format.h>

#include <atomic>
#include <csignal>

#include "base/error.h"

namespace placekb {
namespace {
// Lock-free, so that a signal handler may store to it.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
}  // namespace

int interrupt_signal() noexcept {
  return g_signal.load(std::memory_order_relaxed);
}

void request_interrupt(int sig) noexcept {
  if (sig == 0) {
    g_signal.store(0, std::memory_order_relaxed);
    return;
  }
  int none = 0;
  g_signal.compare_exchange_strong(none, sig, std::memory_order_relaxed);
}

void check_interrupt() {
  if (int sig = interrupt_signal())
    throw Error(Error::Kind::Interrupted, fmt::format("interrupted by {}", signal_name(sig)));
}

std::string signal_name(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return fmt::format("signal {}", sig);
  }
}

}  // namespace placekb
