// SIGINT and SIGTERM, for every subcommand (SPEC §11: an interrupted command says so, rolls
// back what it has not committed and exits non-zero). main.cpp runs each subcommand through
// run_interruptible, which
// - installs handlers for SIGINT and SIGTERM that only record the signal
//   (placekb::request_interrupt, base/interrupt.h). The long loops poll it (ingest before
//   each episode and each pose batch, learn before each fit) and throw
//   Error(Interrupted); the db::Transaction scopes on the way out roll back;
// - puts a SQLite progress handler on every connection opened from then on
//   (sqlite3_auto_extension), so that a long statement stops as well: it fails with
//   SQLITE_INTERRUPT, and SQLite rolls its transaction back;
// - reports the interruption on stderr ("placekb ingest: interrupted by SIGINT while
//   writing episode 'x' ...", or a generic line for commands that add nothing) and returns
//   128 + the signal: 130 for SIGINT, 143 for SIGTERM. A command that finished although
//   the signal came reports that its results are kept, and returns the same code.
// The handlers reset themselves when they run (SA_RESETHAND): a second Ctrl-C ends the
// process at once, as it would without them (SQLite's journal still keeps the store
// whole, as after kill -9).
#pragma once

#include <functional>
#include <string>

namespace placekb::cli {

struct Context;

int run_interruptible(const std::string& command, const std::function<int(const Context&)>& run,
                      const Context& ctx);

}  // namespace placekb::cli
