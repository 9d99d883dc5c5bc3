// placekb::db — the SQLite knowledge store.
//
// A Store owns one sqlite3 connection. It is NOT thread-safe: use one Store per thread
// (SQLite's WAL mode lets many readers run beside one writer across connections).
// REQUIRES: external synchronization when one Store is shared.
//
// Opening a store read-write applies the pragmas every connection needs (WAL, a busy
// timeout that a requested interrupt cuts short (base/interrupt.h), foreign_keys) and
// brings the schema up to date through PRAGMA user_version (see db/schema.cpp and
// docs/schema.md for the tables and their invariants). Opening it read-only writes nothing
// (SPEC section 11): no journal mode, no migration; see OpenOptions.
//
// All SQL goes through Statement, which only binds parameters: no value is ever
// spliced into SQL text.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "base/error.h"
#include "db/store_file.h"

namespace placekb::db {

// A prepared statement. Owns its sqlite3_stmt; movable, not copyable.
// Columns and parameters are 0-based for columns, 1-based for parameters, as in SQLite.
class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(Statement&& o) noexcept;
  Statement& operator=(Statement&& o) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::nullptr_t);
  Statement& bind(int i, int v) { return bind(i, static_cast<int64_t>(v)); }
  Statement& bind(int i, int64_t v);
  Statement& bind(int i, double v);
  Statement& bind(int i, std::string_view v);  // copied (SQLITE_TRANSIENT)
  Statement& bind(int i, const char* v) { return bind(i, std::string_view(v)); }
  Statement& bind(int i, const std::string& v) { return bind(i, std::string_view(v)); }
  Statement& bind_blob(int i, std::span<const std::byte> v);
  Statement& bind_blob_static(int i, const void* p, size_t n);  // caller keeps p alive
  template <typename T>
  Statement& bind(int i, const std::optional<T>& v) {
    return v ? bind(i, *v) : bind(i, nullptr);
  }

  // Binds each argument to parameters 1..N in order.
  template <typename... Args>
  Statement& bind_all(const Args&... args) {
    int i = 1;
    (bind(i++, args), ...);
    return *this;
  }

  // Steps once. Returns true while a row is available, false when done.
  bool step();
  // Steps to completion, for statements that return no rows.
  void run();
  void reset();  // reset and clear bindings

  bool is_null(int col) const;
  int64_t int64(int col) const;
  double real(int col) const;
  std::optional<double> opt_real(int col) const;
  std::string text(int col) const;  // NULL -> ""
  std::optional<std::string> opt_text(int col) const;
  std::string_view text_view(int col) const;       // valid until the next step/reset
  std::span<const std::byte> blob(int col) const;  // valid until the next step/reset

  sqlite3_stmt* get() const { return stmt_; }
  explicit operator bool() const { return stmt_ != nullptr; }

 private:
  void check(int rc) const;
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
};

// How Store::open opens a file. Errors (placekb::Error, each naming the file):
//   NotFound         the file does not exist (and create is false or read_only is true), or
//                    the directory it would be created in does not;
//   InvalidArgument  the path is a directory;
//   Permission       a read-write open of a store this process may not write (read-only
//                    file or directory), or a create in a read-only directory;
//   InvalidInput     the file is no SQLite database;
//   Database         anything else SQLite reports (damaged, locked past the busy timeout,
//                    a schema newer than this build's, no placekb schema on a read-only
//                    open).
struct OpenOptions {
  // Read-only: SQLite's mode=ro (plus immutable=1 only when there is no -wal file and this
  // process may not write the file or its directory: a store in a read-only directory can
  // then be read at all, and no -wal or -shm file of ours appears beside another's store).
  // Nothing is written at open: no journal mode change, no migration; a store of an older
  // schema version (kOldestReadableSchema or later) is read as it is.
  bool read_only = false;
  bool create = true;  // create the file when missing (ignored with read_only)
  // How long a connection waits for another one's lock (writers wait for each other's
  // transactions, a new store's schema creation included) before it fails.
  int busy_timeout_ms = 60000;
  // PRAGMA mmap_size: bytes of the file read through a memory map instead of a pread per
  // page (0: SQLite's default). Long-lived readers (the Prolog layer) set it.
  int64_t mmap_bytes = 0;
};

// What a cache of stored rows compares to know that it is still valid: the stamp moves
// with every row this connection writes (committed or not) and with every commit of
// another connection that this connection's next read can see. Taken inside a read
// transaction it describes that transaction's snapshot (see ReadSnapshot).
// Store::change_stamp() takes one.
struct ChangeStamp {
  int64_t data_version = -1;  // PRAGMA data_version: other connections' commits
  int64_t changes = -1;       // Store::total_changes(): this connection's writes
  bool operator==(const ChangeStamp&) const = default;
};

class Store {
 public:
  // Opens (and, unless read-only, migrates) the store at path. ":memory:" works.
  static Store open(const std::string& path, const OpenOptions& opts = {});

  Store() = default;
  ~Store();
  Store(Store&& o) noexcept;
  Store& operator=(Store&& o) noexcept;
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  Statement prepare(std::string_view sql) const;
  // The connection's statement pool, for fixed SQL that runs many times (one insert per
  // model, one cursor per Prolog call). A lease takes an idle statement of that SQL from
  // the pool, or prepares one; when the lease ends the statement is reset and its
  // bindings cleared (so a query left half-stepped holds no read transaction open) and it
  // goes back to the pool, which keeps up to kMaxIdlePerSql idle statements per SQL.
  // Several leases of one SQL may be out at once (nested cursors of one query).
  // REQUIRES: every lease ends before the store is closed, destroyed or assigned to; a
  // lease survives the store being moved.
  class Lease;
  Lease cached(std::string_view sql) const;
  size_t pooled_statements() const;    // idle statements in the pool
  size_t prepared_statements() const;  // every statement of the connection, pooled or not
  static int64_t memory_used();        // bytes SQLite has allocated, all connections
  static constexpr size_t kMaxIdlePerSql = 8;

  void exec(std::string_view sql) const;  // for fixed SQL without parameters only

  int64_t last_insert_rowid() const;
  int changes() const;
  // Rows written by this connection since it opened (sqlite3_total_changes64).
  int64_t total_changes() const;
  // The current ChangeStamp (a ReadSnapshot's, which ends at once). Steps one pooled
  // statement: outside a transaction that step opens a read transaction of its own (and
  // ends it), inside one it costs a few hundred ns.
  ChangeStamp change_stamp() const;
  int schema_version() const;
  bool read_only() const { return read_only_; }
  const std::string& path() const { return path_; }
  // The raw connection, for code inside db/ (blob handles, transactions) and for tests.
  sqlite3* handle() const { return db_; }

  // The schema version this build writes. Older stores are migrated on a read-write open.
  static int current_schema_version();
  // The oldest schema version a read-only open reads (as it is, without migrating).
  static constexpr int kOldestReadableSchema = 1;

 private:
  void migrate(const OpenOptions& opts);
  void check_readable(int version) const;  // throws unless a read-only open can read version
  void close();
  FileHold hold_;  // declared before db_: released after the connection closes
  sqlite3* db_ = nullptr;
  std::string path_;
  bool read_only_ = false;
  struct SqlHash {
    using is_transparent = void;
    size_t operator()(std::string_view s) const noexcept {
      return std::hash<std::string_view>{}(s);
    }
  };
  // Idle statements by SQL. Node-based, so a lease's pointer to its SQL's list stays valid
  // as the map grows and when the store is moved.
  mutable std::unordered_map<std::string, std::vector<Statement>, SqlHash, std::equal_to<>> pool_;
};

class Store::Lease {
 public:
  Lease() = default;
  ~Lease() { give_back(); }
  Lease(Lease&& o) noexcept : idle_(std::exchange(o.idle_, nullptr)), st_(std::move(o.st_)) {}
  Lease& operator=(Lease&& o) noexcept;
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  Statement* operator->() { return &st_; }
  const Statement* operator->() const { return &st_; }
  Statement& operator*() { return st_; }
  const Statement& operator*() const { return st_; }

 private:
  friend class Store;
  Lease(std::vector<Statement>* idle, Statement st) : idle_(idle), st_(std::move(st)) {}
  void give_back() noexcept;
  std::vector<Statement>* idle_ = nullptr;  // the pool's list for this SQL
  Statement st_;
};

// Holds the connection's read transaction open while it lives (a stepped statement), so
// that everything read meanwhile comes from one snapshot, and says which one. A blob
// handle or statement opened meanwhile keeps that snapshot after the ReadSnapshot ends.
// REQUIRES: the store outlives it.
class ReadSnapshot {
 public:
  explicit ReadSnapshot(const Store& store);
  const ChangeStamp& stamp() const { return stamp_; }

 private:
  Store::Lease hold_;
  ChangeStamp stamp_;
};

// A write transaction that nests. In autocommit mode it is BEGIN IMMEDIATE (so a writer
// waits for the lock up front instead of failing half-way); inside a transaction it is a
// SAVEPOINT, so that an inner scope commits into the outer transaction or rolls back only
// its own writes. Rolls back what it wrote on destruction unless commit() ran. On a
// read-only store it throws Error(Permission) naming the file.
class Transaction {
 public:
  explicit Transaction(const Store& store);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  const Store& store_;
  bool nested_ = false;
  bool done_ = false;
};

// Throws placekb::Error(Database) with SQLite's message when rc is an error code: naming
// the store's file when the file failed (read-only, full, locked, I/O error, damaged),
// else quoting what (the statement).
void check_sqlite(sqlite3* db, int rc, std::string_view what);

}  // namespace placekb::db
