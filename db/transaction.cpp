// The store's transactions: the read snapshot behind the change stamp (db::ReadSnapshot)
// and the nesting write transaction (db::Transaction). db/store.h states the contracts.
#include "db/store.h"

#include <fmt/format.h>

#include <string>

namespace placekb::db {

// ---- ReadSnapshot ----------------------------------------------------------------

ReadSnapshot::ReadSnapshot(const Store& store) : hold_(store.cached("PRAGMA data_version")) {
  hold_->step();  // the statement now holds the read transaction until hold_ ends
  stamp_ = {hold_->int64(0), store.total_changes()};
}

// ---- Transaction -----------------------------------------------------------------

namespace {
constexpr const char* kSavepoint = "placekb_nested";
}

Transaction::Transaction(const Store& store) : store_(store) {
  if (store.read_only()) {
    throw Error(Error::Kind::Permission,
                fmt::format("cannot write store '{}': it is open read-only", store.path()));
  }
  nested_ = !sqlite3_get_autocommit(store.handle());
  store_.exec(nested_ ? std::string("SAVEPOINT ") + kSavepoint : std::string("BEGIN IMMEDIATE"));
}

Transaction::~Transaction() {
  if (done_) return;
  if (!nested_) {
    // ROLLBACK may fail if SQLite already rolled back (e.g. SQLITE_FULL); nothing to do.
    sqlite3_exec(store_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
    return;
  }
  // Undo this scope's writes and drop the savepoint; the outer transaction goes on. A
  // failure here (the outer transaction already rolled back) leaves nothing to undo.
  const std::string undo = std::string("ROLLBACK TO ") + kSavepoint + "; RELEASE " + kSavepoint;
  sqlite3_exec(store_.handle(), undo.c_str(), nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  store_.exec(nested_ ? std::string("RELEASE ") + kSavepoint : std::string("COMMIT"));
  done_ = true;
}

}  // namespace placekb::db
