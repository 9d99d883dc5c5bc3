// placekb::db — the SQLite knowledge store.
//
// A Store owns one sqlite3 connection. It is NOT thread-safe: use one Store per thread
// (SQLite's WAL mode lets many readers run beside one writer across connections).
// REQUIRES: external synchronization when one Store is shared.
//
// Opening a store applies the pragmas every connection needs (WAL, busy_timeout,
// foreign_keys) and brings the schema up to date through PRAGMA user_version
// (see db/schema.cpp and docs/schema.md for the tables and their invariants).
//
// All SQL goes through Statement, which only binds parameters: no value is ever
// spliced into SQL text.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "base/error.h"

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

struct OpenOptions {
  bool read_only = false;
  bool create = true;  // create the file when missing (ignored with read_only)
  int busy_timeout_ms = 10000;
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
  // A statement prepared once per connection and kept, for fixed SQL that runs many
  // times (one insert per model). The lease resets it and clears its bindings when it
  // goes out of scope, so a query left half-stepped holds no read transaction open. The
  // same SQL must not be leased twice at once.
  class Lease;
  Lease cached(std::string_view sql) const;
  void exec(std::string_view sql) const;  // for fixed SQL without parameters only

  int64_t last_insert_rowid() const;
  int changes() const;
  int schema_version() const;
  bool read_only() const { return read_only_; }
  const std::string& path() const { return path_; }
  sqlite3* handle() const { return db_; }

  // The schema version this build writes. Older stores are migrated on open.
  static int current_schema_version();

 private:
  void migrate();
  void close();
  sqlite3* db_ = nullptr;
  std::string path_;
  bool read_only_ = false;
  // Node-based, so references handed out by cached() stay valid as it grows.
  mutable std::unordered_map<std::string, Statement> cache_;
};

class Store::Lease {
 public:
  explicit Lease(Statement& s) : s_(&s) {}
  ~Lease() {
    if (s_) s_->reset();
  }
  Lease(Lease&& o) noexcept : s_(std::exchange(o.s_, nullptr)) {}
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  Lease& operator=(Lease&&) = delete;
  Statement* operator->() const { return s_; }
  Statement& operator*() const { return *s_; }

 private:
  Statement* s_;
};

// RAII transaction: BEGIN IMMEDIATE on construction (so a writer waits for the lock up
// front instead of failing half-way), ROLLBACK on destruction unless commit() ran.
class Transaction {
 public:
  explicit Transaction(const Store& store);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  const Store& store_;
  bool done_ = false;
};

// Throws placekb::Error(Database) with SQLite's message when rc is an error code.
void check_sqlite(sqlite3* db, int rc, std::string_view what);

}  // namespace placekb::db
