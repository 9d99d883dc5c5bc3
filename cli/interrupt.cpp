#include "cli/interrupt.h"

#include <fmt/format.h>
#include <signal.h>
#include <sqlite3.h>

#include <cstdio>
#include <string_view>

#include "base/error.h"
#include "base/interrupt.h"
#include "cli/command.h"

namespace placekb::cli {
namespace {

void on_signal(int sig) {
  placekb::request_interrupt(sig);
}

// SQLite calls this every kProgressOps virtual-machine steps of a statement; non-zero stops
// the statement with SQLITE_INTERRUPT. Short statements (a ROLLBACK) never reach a call.
constexpr int kProgressOps = 1000;
int progress(void*) {
  return placekb::interrupted() ? 1 : 0;
}

// Runs for every connection opened after sqlite3_auto_extension registered it.
int on_open(sqlite3* db, const char**, const sqlite3_api_routines*) {
  sqlite3_progress_handler(db, kProgressOps, progress, nullptr);
  return SQLITE_OK;
}

void install() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  // SA_RESTART: a read or write that the signal lands in goes on; the loops see the flag.
  sa.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // The cast is SQLite's documented form: the entry point takes the generic type.
  sqlite3_auto_extension(reinterpret_cast<void (*)()>(on_open));
}

int report(const std::string& command, std::string_view what) {
  std::fflush(stdout);
  fmt::print(stderr, "placekb {}: {}\n", command, what);
  return 128 + placekb::interrupt_signal();
}

}  // namespace

int run_interruptible(const std::string& command, const std::function<int(const Context&)>& run,
                      const Context& ctx) {
  install();
  const auto generic = [] {
    return fmt::format("interrupted by {}: stopped, and rolled back what it had not committed",
                       signal_name(interrupt_signal()));
  };
  try {
    const int rc = run(ctx);
    if (!interrupted()) return rc;
    return report(command, fmt::format("interrupted by {} as it finished: its results are kept",
                                       signal_name(interrupt_signal())));
  } catch (const Error& e) {
    if (!interrupted()) throw;
    // Error(Interrupted) with more than check_interrupt's words says what was kept.
    const bool detailed =
        e.kind() == Error::Kind::Interrupted &&
        e.what() != fmt::format("interrupted by {}", signal_name(interrupt_signal()));
    return report(command, detailed ? std::string(e.what()) : generic());
  } catch (const std::exception&) {
    if (!interrupted()) throw;
    return report(command, generic());
  }
}

}  // namespace placekb::cli
