#include "db/store.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <thread>
#include <utility>

#include "base/interrupt.h"
#include "db/schema.h"

namespace placekb::db {

namespace {

// SQLite's busy timeout, as a busy handler that also stops waiting once an interrupt is
// requested (base/interrupt.h): Ctrl-C on a command that waits for another's write lock
// ends it at once, not after the timeout. arg carries the timeout in milliseconds; tries is
// how often the handler ran for this lock. The delays are SQLite's own schedule.
int busy_wait(void* arg, int tries) {
  static constexpr std::array<int, 12> kDelays = {1, 2, 5, 10, 15, 20, 25, 25, 25, 50, 50, 100};
  const auto timeout = static_cast<int64_t>(reinterpret_cast<intptr_t>(arg));
  if (interrupted()) return 0;
  int64_t waited = 0;
  for (int i = 0; i < tries; ++i) waited += kDelays[std::min<size_t>(i, kDelays.size() - 1)];
  if (waited >= timeout) return 0;
  const int64_t delay = kDelays[std::min<size_t>(tries, kDelays.size() - 1)];
  std::this_thread::sleep_for(std::chrono::milliseconds(std::min(delay, timeout - waited)));
  return interrupted() ? 0 : 1;
}

}  // namespace

void check_sqlite(sqlite3* db, int rc, std::string_view what) {
  if (rc == SQLITE_OK || rc == SQLITE_ROW || rc == SQLITE_DONE) return;
  const char* msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  throw Error(Error::Kind::Database, fmt::format("sqlite: {}: {}", what, msg));
}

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

// ---- Store -----------------------------------------------------------------------

Store Store::open(const std::string& path, const OpenOptions& opts) {
  Store s;
  s.path_ = path;
  s.read_only_ = opts.read_only;
  int flags = SQLITE_OPEN_NOMUTEX;  // a Store belongs to one thread at a time
  if (opts.read_only) {
    flags |= SQLITE_OPEN_READONLY;
  } else {
    flags |= SQLITE_OPEN_READWRITE;
    if (opts.create) flags |= SQLITE_OPEN_CREATE;
  }
  int rc = sqlite3_open_v2(path.c_str(), &s.db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg = s.db_ ? sqlite3_errmsg(s.db_) : sqlite3_errstr(rc);
    Error::Kind kind = (rc == SQLITE_CANTOPEN) ? Error::Kind::NotFound : Error::Kind::Database;
    throw Error(kind, fmt::format("cannot open store '{}': {}", path, msg));
  }
  sqlite3_extended_result_codes(s.db_, 1);
  sqlite3_busy_handler(s.db_, busy_wait,
                       reinterpret_cast<void*>(static_cast<intptr_t>(opts.busy_timeout_ms)));
  s.exec("PRAGMA foreign_keys = ON");
  if (opts.mmap_bytes > 0) s.exec(fmt::format("PRAGMA mmap_size = {}", opts.mmap_bytes));
  if (!opts.read_only) {
    // WAL: readers (a planner in swipl) never block the writer (an ingest) or vice versa.
    // synchronous=NORMAL is durable across process crashes in WAL mode; only an OS crash
    // can lose the last committed transactions, never corrupt the store.
    if (path != ":memory:") s.exec("PRAGMA journal_mode = WAL");
    s.exec("PRAGMA synchronous = NORMAL");
    s.migrate();
  } else if (s.schema_version() != current_schema_version()) {
    throw Error(Error::Kind::Database,
                fmt::format("store '{}' has schema version {}, this build reads version {}; "
                            "open it once read-write to migrate",
                            path, s.schema_version(), current_schema_version()));
  }
  return s;
}

void Store::close() {
  pool_.clear();  // finalized before the connection closes
  if (db_) sqlite3_close_v2(db_);
  db_ = nullptr;
}

Store::~Store() {
  close();
}

Store::Store(Store&& o) noexcept
    : db_(std::exchange(o.db_, nullptr)),
      path_(std::move(o.path_)),
      read_only_(o.read_only_),
      pool_(std::move(o.pool_)) {}

Store& Store::operator=(Store&& o) noexcept {
  if (this != &o) {
    close();
    db_ = std::exchange(o.db_, nullptr);
    pool_ = std::move(o.pool_);
    path_ = std::move(o.path_);
    read_only_ = o.read_only_;
  }
  return *this;
}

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

void Store::exec(std::string_view sql) const {
  if (!db_) throw Error(Error::Kind::Permission, "store is closed");
  std::string s(sql);
  char* err = nullptr;
  int rc = sqlite3_exec(db_, s.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errstr(rc);
    sqlite3_free(err);
    throw Error(Error::Kind::Database, fmt::format("sqlite: {}", msg));
  }
}

int64_t Store::last_insert_rowid() const {
  return sqlite3_last_insert_rowid(db_);
}
int Store::changes() const {
  return sqlite3_changes(db_);
}
int64_t Store::total_changes() const {
  return sqlite3_total_changes64(db_);
}

ChangeStamp Store::change_stamp() const {
  return ReadSnapshot(*this).stamp();
}

// ---- ReadSnapshot ----------------------------------------------------------------

ReadSnapshot::ReadSnapshot(const Store& store) : hold_(store.cached("PRAGMA data_version")) {
  hold_->step();  // the statement now holds the read transaction until hold_ ends
  stamp_ = {hold_->int64(0), store.total_changes()};
}

size_t Store::prepared_statements() const {
  size_t n = 0;
  for (sqlite3_stmt* st = sqlite3_next_stmt(db_, nullptr); st; st = sqlite3_next_stmt(db_, st)) ++n;
  return n;
}

int64_t Store::memory_used() {
  return sqlite3_memory_used();
}

int Store::schema_version() const {
  Statement st = prepare("PRAGMA user_version");
  st.step();
  return static_cast<int>(st.int64(0));
}

int Store::current_schema_version() {
  return static_cast<int>(kMigrations.size());
}

void Store::migrate() {
  int v = schema_version();
  if (v > current_schema_version()) {
    throw Error(Error::Kind::Database,
                fmt::format("store '{}' has schema version {}, newer than this build's {}", path_,
                            v, current_schema_version()));
  }
  for (; v < current_schema_version(); ++v) {
    Transaction tx(*this);
    exec(kMigrations[static_cast<size_t>(v)]);
    // PRAGMA takes no bound parameters; the value is our own integer.
    exec(fmt::format("PRAGMA user_version = {}", v + 1));
    tx.commit();
  }
}

// ---- Transaction -----------------------------------------------------------------

namespace {
constexpr const char* kSavepoint = "placekb_nested";
}

Transaction::Transaction(const Store& store) : store_(store) {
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
