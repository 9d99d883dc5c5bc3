// Prepared statements (db::Statement) and the connection's statement cache
// (Store::cached, Store::Lease), kept apart from opening and migrating a store
// (db/store.cpp). db/store.h states the contracts.
#include "db/store.h"

#include <fmt/format.h>

#include <string>
#include <utility>
#include <vector>

namespace placekb::db {

// ---- Statement -------------------------------------------------------------------

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  int rc = sqlite3_prepare_v3(db, sql.data(), static_cast<int>(sql.size()),
                              SQLITE_PREPARE_PERSISTENT, &stmt_, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg = sqlite3_errmsg(db);
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
    throw Error(Error::Kind::Database, fmt::format("sqlite: prepare '{}': {}", sql, msg));
  }
}

Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

Statement::Statement(Statement&& o) noexcept : stmt_(std::exchange(o.stmt_, nullptr)), db_(o.db_) {}

Statement& Statement::operator=(Statement&& o) noexcept {
  if (this != &o) {
    sqlite3_finalize(stmt_);
    stmt_ = std::exchange(o.stmt_, nullptr);
    db_ = o.db_;
  }
  return *this;
}

void Statement::check(int rc) const {
  if (rc != SQLITE_OK) check_sqlite(db_, rc, sqlite3_sql(stmt_) ? sqlite3_sql(stmt_) : "bind");
}

Statement& Statement::bind(int i, std::nullptr_t) {
  check(sqlite3_bind_null(stmt_, i));
  return *this;
}
Statement& Statement::bind(int i, int64_t v) {
  check(sqlite3_bind_int64(stmt_, i, v));
  return *this;
}
Statement& Statement::bind(int i, double v) {
  check(sqlite3_bind_double(stmt_, i, v));
  return *this;
}
Statement& Statement::bind(int i, std::string_view v) {
  check(sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  return *this;
}
Statement& Statement::bind_blob(int i, std::span<const std::byte> v) {
  check(sqlite3_bind_blob64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT));
  return *this;
}
Statement& Statement::bind_blob_static(int i, const void* p, size_t n) {
  check(sqlite3_bind_blob64(stmt_, i, p, n, SQLITE_STATIC));
  return *this;
}

bool Statement::step() {
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  std::string sql = sqlite3_sql(stmt_) ? sqlite3_sql(stmt_) : "";
  sqlite3_reset(stmt_);
  check_sqlite(db_, rc, sql);
  return false;
}

void Statement::run() {
  while (step()) {
  }
  sqlite3_reset(stmt_);
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::is_null(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}
int64_t Statement::int64(int col) const {
  return sqlite3_column_int64(stmt_, col);
}
double Statement::real(int col) const {
  return sqlite3_column_double(stmt_, col);
}
std::optional<double> Statement::opt_real(int col) const {
  if (is_null(col)) return std::nullopt;
  return real(col);
}
std::string_view Statement::text_view(int col) const {
  auto p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  if (!p) return {};
  return {p, static_cast<size_t>(sqlite3_column_bytes(stmt_, col))};
}
std::string Statement::text(int col) const {
  return std::string(text_view(col));
}
std::optional<std::string> Statement::opt_text(int col) const {
  if (is_null(col)) return std::nullopt;
  return text(col);
}
std::span<const std::byte> Statement::blob(int col) const {
  auto p = static_cast<const std::byte*>(sqlite3_column_blob(stmt_, col));
  return {p, static_cast<size_t>(sqlite3_column_bytes(stmt_, col))};
}

// ---- the statement cache ------------------------------------------------------

Statement Store::prepare(std::string_view sql) const {
  if (!db_) throw Error(Error::Kind::Permission, "store is closed");
  return Statement(db_, sql);
}

Store::Lease Store::cached(std::string_view sql) const {
  if (!db_) throw Error(Error::Kind::Permission, "store is closed");
  auto it = pool_.find(sql);
  if (it == pool_.end()) it = pool_.emplace(std::string(sql), std::vector<Statement>()).first;
  std::vector<Statement>& idle = it->second;
  if (idle.empty()) return Lease(&idle, Statement(db_, sql));
  Statement st = std::move(idle.back());
  idle.pop_back();
  return Lease(&idle, std::move(st));
}

size_t Store::pooled_statements() const {
  size_t n = 0;
  for (const auto& [sql, idle] : pool_) n += idle.size();
  return n;
}

Store::Lease& Store::Lease::operator=(Lease&& o) noexcept {
  if (this != &o) {
    give_back();
    idle_ = std::exchange(o.idle_, nullptr);
    st_ = std::move(o.st_);
  }
  return *this;
}

void Store::Lease::give_back() noexcept {
  if (!idle_ || !st_) return;
  st_.reset();
  try {
    if (idle_->size() < kMaxIdlePerSql) idle_->push_back(std::move(st_));
  } catch (...) {
    // Out of memory while pooling: the statement is simply finalized.
  }
  idle_ = nullptr;
  st_ = Statement();
}

size_t Store::prepared_statements() const {
  size_t n = 0;
  for (sqlite3_stmt* st = sqlite3_next_stmt(db_, nullptr); st; st = sqlite3_next_stmt(db_, st)) ++n;
  return n;
}

}  // namespace placekb::db
