// Opening, closing and migrating a store, and the connection-wide calls (exec, change
// counts, the change stamp). Statements and their cache are in db/statement.cpp, the
// transactions in db/transaction.cpp; db/store.h states the contracts.
#include "db/store.h"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <thread>
#include <utility>

#include "base/interrupt.h"
#include "db/schema.h"

namespace placekb::db {

namespace {

// A failure of the store's file rather than of a statement (read-only, full, locked past
// the busy timeout, an I/O error, damage): the message names the file, not the SQL, which
// tells a user nothing (SPEC section 11). Empty for the other result codes.
std::string file_error(sqlite3* db, int rc, const char* msg) {
  const char* file = db ? sqlite3_db_filename(db, "main") : nullptr;
  if (!file || !*file) return {};
  switch (rc & 0xff) {
    case SQLITE_READONLY:
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_PERM:
      return fmt::format("cannot write store '{}': {}", file, msg);
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return fmt::format("store '{}' stayed locked by another process: {}", file, msg);
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return fmt::format("store '{}' is damaged: {}", file, msg);
    default:
      return {};
  }
}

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
  if (std::string text = file_error(db, rc, msg); !text.empty()) {
    throw Error(Error::Kind::Database, text);
  }
  throw Error(Error::Kind::Database, fmt::format("sqlite: {}: {}", what, msg));
}

// ---- Store -----------------------------------------------------------------------

namespace {

namespace fs = std::filesystem;

bool in_memory(const std::string& path) {
  return path.empty() || path == ":memory:";
}

std::string directory_of(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? std::string(".") : dir.string();
}

// Whether this process (its effective ids) may write the file, or create files in the
// directory: what SQLite needs for a write, and for the -wal and -shm files of a WAL store.
bool may_write(const std::string& file) {
  return faccessat(AT_FDCWD, file.c_str(), W_OK, AT_EACCESS) == 0;
}
bool may_create_in(const std::string& dir) {
  return faccessat(AT_FDCWD, dir.c_str(), W_OK | X_OK, AT_EACCESS) == 0;
}

// Checks the path before SQLite sees it, so that a missing file, a directory or a missing
// directory get a message of their own (SQLite says "unable to open database file" or
// "disk I/O error").
void check_store_path(const std::string& path, const OpenOptions& opts) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      throw Error(Error::Kind::InvalidArgument,
                  fmt::format("store '{}' is a directory, not a store file", path));
    }
    return;
  }
  const int err = errno;
  if (err != ENOENT) {
    throw Error(err == EACCES ? Error::Kind::Permission : Error::Kind::NotFound,
                fmt::format("cannot open store '{}': {}", path, std::strerror(err)));
  }
  if (opts.read_only || !opts.create) {
    throw Error(Error::Kind::NotFound, fmt::format("store '{}' does not exist", path));
  }
  const std::string dir = directory_of(path);
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    throw Error(Error::Kind::NotFound,
                fmt::format("cannot create store '{}': no directory '{}'", path, dir));
  }
  if (!may_create_in(dir)) {
    throw Error(Error::Kind::Permission,
                fmt::format("cannot create store '{}': read-only directory '{}'", path, dir));
  }
}

// Why this process cannot write the existing store at path, if it cannot.
std::optional<std::string> write_obstacle(const std::string& path) {
  if (!may_write(path)) return std::string("read-only file");
  const std::string dir = directory_of(path);
  if (!may_create_in(dir)) {
    return fmt::format(
        "read-only directory '{}' (SQLite keeps the store's -wal and -shm files "
        "beside it)",
        dir);
  }
  return std::nullopt;
}

// The SQLite URI of a read-only open (SPEC section 11): mode=ro, so that nothing is
// written, and immutable=1 only when there is no -wal file (no writer is connected: a WAL
// writer keeps one while it is) and this process may not write the file or its directory.
// There, without immutable, SQLite either cannot read a WAL store at all (it needs a -shm
// file, and cannot create one in a read-only directory) or leaves -wal and -shm files of
// this user beside someone else's store, which its owner then may not write. With
// immutable SQLite takes no locks and does not look for changes, so it is not used where
// this process could be the one to write next (its own store), and never beside a -wal file.
std::string read_only_uri(const std::string& path) {
  std::string uri = path.starts_with('/') ? "file://" : "file:";
  for (const char c : path) {
    if (c == '%' || c == '?' || c == '#') {
      uri += fmt::format("%{:02X}", static_cast<unsigned char>(c));
    } else {
      uri += c;
    }
  }
  uri += "?mode=ro";
  struct stat st {};
  const bool wal = ::stat((path + "-wal").c_str(), &st) == 0;
  if (!wal && !(may_write(path) && may_create_in(directory_of(path)))) uri += "&immutable=1";
  return uri;
}

// Runs sql (one or more statements) and returns SQLite's result code; the first column of
// the first row goes to *first when given, the error message to *msg.
int run_sql(sqlite3* db, const std::string& sql, std::string* msg, std::string* first = nullptr) {
  auto on_row = [](void* out, int n, char** values, char**) -> int {
    auto* s = static_cast<std::string*>(out);
    if (s && s->empty() && n > 0 && values[0]) *s = values[0];
    return 0;
  };
  if (first) first->clear();
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), on_row, first, &err);
  if (rc != SQLITE_OK && msg) *msg = err ? err : sqlite3_errstr(rc);
  sqlite3_free(err);
  return rc;
}

// What a failure while opening the store means, in words that name the store instead of
// quoting SQL: rc is SQLite's (extended) result code, msg its message.
Error open_error(const std::string& path, const OpenOptions& opts, int rc, const std::string& msg) {
  switch (rc & 0xff) {
    case SQLITE_NOTADB:
      return Error(Error::Kind::InvalidInput,
                   fmt::format("'{}' is not a placekb store: {}", path, msg));
    case SQLITE_CORRUPT:
      return Error(Error::Kind::Database, fmt::format("store '{}' is damaged: {}", path, msg));
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Error(Error::Kind::Database,
                   fmt::format("store '{}' stayed locked by another process for {} s: {}", path,
                               opts.busy_timeout_ms / 1000.0, msg));
    case SQLITE_FULL:
      return Error(Error::Kind::Database, fmt::format("cannot write store '{}': {}", path, msg));
    default:
      break;
  }
  if (!opts.read_only) {
    if (auto why = write_obstacle(path)) {
      return Error(Error::Kind::Permission, fmt::format("cannot write store '{}': {}", path, *why));
    }
  }
  return Error(Error::Kind::Database, fmt::format("cannot {} store '{}': {}",
                                                  opts.read_only ? "read" : "open", path, msg));
}

// PRAGMA journal_mode = WAL, retried while another connection holds the lock it needs (two
// processes opening a new store at once), for up to timeout_ms.
int set_wal(sqlite3* db, int timeout_ms, std::string* msg) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (int delay_ms = 1;; delay_ms = std::min(delay_ms * 2, 50)) {
    std::string mode;
    const int rc = run_sql(db, "PRAGMA journal_mode = WAL", msg, &mode);
    const bool busy = (rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED;
    if ((rc == SQLITE_OK && mode == "wal") || (rc != SQLITE_OK && !busy)) return rc;
    if (std::chrono::steady_clock::now() >= deadline || interrupted()) return rc;  // or busy
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  }
}

}  // namespace

Store Store::open(const std::string& path, const OpenOptions& opts) {
  const bool memory = in_memory(path);
  if (!memory) check_store_path(path, opts);
  Store s;
  s.path_ = path;
  s.read_only_ = opts.read_only;
  int flags = SQLITE_OPEN_NOMUTEX;  // a Store belongs to one thread at a time
  std::string target = path;
  if (opts.read_only) {
    flags |= SQLITE_OPEN_READONLY;
    if (!memory) {
      flags |= SQLITE_OPEN_URI;
      target = read_only_uri(path);
    }
  } else {
    flags |= SQLITE_OPEN_READWRITE;
    if (opts.create) flags |= SQLITE_OPEN_CREATE;
  }
  if (!memory) s.hold_ = FileHold::take(path, !opts.read_only && opts.create);
  int rc = sqlite3_open_v2(target.c_str(), &s.db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg = s.db_ ? sqlite3_errmsg(s.db_) : sqlite3_errstr(rc);
    throw open_error(path, opts, s.db_ ? sqlite3_extended_errcode(s.db_) : rc, msg);
  }
  sqlite3_extended_result_codes(s.db_, 1);
  sqlite3_busy_handler(s.db_, busy_wait,
                       reinterpret_cast<void*>(static_cast<intptr_t>(opts.busy_timeout_ms)));
  // SQLite opens a file it may not write read-only without a word; writes would fail later
  // with "attempt to write a readonly database", quoting SQL.
  if (!opts.read_only && !memory && sqlite3_db_readonly(s.db_, "main") == 1) {
    throw Error(Error::Kind::Permission,
                fmt::format("cannot write store '{}': {}", path,
                            write_obstacle(path).value_or("opened read-only by SQLite")));
  }
  std::string msg;
  auto fail = [&](int code) { return open_error(path, opts, code, msg); };
  // Connection settings, not writes: they hold for this connection only.
  if ((rc = run_sql(s.db_, "PRAGMA foreign_keys = ON", &msg)) != SQLITE_OK) throw fail(rc);
  if (opts.mmap_bytes > 0 &&
      (rc = run_sql(s.db_, fmt::format("PRAGMA mmap_size = {}", opts.mmap_bytes), &msg)) !=
          SQLITE_OK) {
    throw fail(rc);
  }
  if (opts.read_only) {
    // No journal mode, no migration: a read-only open writes nothing (SPEC section 11).
    std::string v;
    if ((rc = run_sql(s.db_, "PRAGMA user_version", &msg, &v)) != SQLITE_OK) throw fail(rc);
    s.check_readable(std::stoi(v));
    return s;
  }
  // WAL: readers (a planner in swipl) never block the writer (an ingest) or vice versa.
  // synchronous=NORMAL is durable across process crashes in WAL mode; only an OS crash
  // can lose the last committed transactions, never corrupt the store.
  if (!memory && (rc = set_wal(s.db_, opts.busy_timeout_ms, &msg)) != SQLITE_OK) throw fail(rc);
  if ((rc = run_sql(s.db_, "PRAGMA synchronous = NORMAL", &msg)) != SQLITE_OK) throw fail(rc);
  s.migrate(opts);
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
    : hold_(std::move(o.hold_)),
      db_(std::exchange(o.db_, nullptr)),
      path_(std::move(o.path_)),
      read_only_(o.read_only_),
      pool_(std::move(o.pool_)) {}

Store& Store::operator=(Store&& o) noexcept {
  if (this != &o) {
    close();
    hold_ = std::move(o.hold_);
    db_ = std::exchange(o.db_, nullptr);
    pool_ = std::move(o.pool_);
    path_ = std::move(o.path_);
    read_only_ = o.read_only_;
  }
  return *this;
}

void Store::exec(std::string_view sql) const {
  if (!db_) throw Error(Error::Kind::Permission, "store is closed");
  std::string s(sql);
  char* err = nullptr;
  int rc = sqlite3_exec(db_, s.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errstr(rc);
    sqlite3_free(err);
    if (std::string text = file_error(db_, rc, msg.c_str()); !text.empty()) {
      throw Error(Error::Kind::Database, text);
    }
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

void Store::check_readable(int version) const {
  if (version > current_schema_version()) {
    throw Error(Error::Kind::Database,
                fmt::format("store '{}' has schema version {}, newer than this build's {}", path_,
                            version, current_schema_version()));
  }
  if (version < kOldestReadableSchema) {
    throw Error(Error::Kind::Database,
                fmt::format("store '{}' holds no placekb schema (schema version {}); a command "
                            "that writes (ingest, import-csv) creates it",
                            path_, version));
  }
}

// Several processes may open a new store at once (concurrent ingests): each migration
// runs in one BEGIN IMMEDIATE transaction that reads the version again once it holds the
// write lock, so the second process finds the schema made and does nothing.
void Store::migrate(const OpenOptions& opts) {
  std::string msg, v;
  auto fail = [&](int rc) { return open_error(path_, opts, rc, msg); };
  int rc = run_sql(db_, "PRAGMA user_version", &msg, &v);
  if (rc != SQLITE_OK) throw fail(rc);
  if (std::stoi(v) == current_schema_version()) return;
  if ((rc = run_sql(db_, "BEGIN IMMEDIATE", &msg)) != SQLITE_OK) throw fail(rc);
  try {
    if ((rc = run_sql(db_, "PRAGMA user_version", &msg, &v)) != SQLITE_OK) throw fail(rc);
    int version = std::stoi(v);
    if (version > current_schema_version()) check_readable(version);  // throws
    std::string tables;
    if (version == 0 &&
        (rc = run_sql(db_, "SELECT count(*) FROM sqlite_master", &msg, &tables)) != SQLITE_OK) {
      throw fail(rc);
    }
    if (version == 0 && tables != "0") {
      throw Error(Error::Kind::InvalidInput,
                  fmt::format("'{}' is not a placekb store: an SQLite database with tables of "
                              "its own and no placekb schema",
                              path_));
    }
    for (; version < current_schema_version(); ++version) {
      if ((rc = run_sql(db_, std::string(kMigrations[static_cast<size_t>(version)]), &msg)) !=
          SQLITE_OK) {
        throw fail(rc);
      }
      // PRAGMA takes no bound parameters; the value is our own integer.
      if ((rc = run_sql(db_, fmt::format("PRAGMA user_version = {}", version + 1), &msg)) !=
          SQLITE_OK) {
        throw fail(rc);
      }
    }
    if ((rc = run_sql(db_, "COMMIT", &msg)) != SQLITE_OK) throw fail(rc);
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

}  // namespace placekb::db
