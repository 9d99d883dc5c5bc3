#include "db/store_file.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <cerrno>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace placekb::db {
namespace {

bool same_file(int fd, const std::string& path) {
  struct stat a {
  }, b{};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
         a.st_ino == b.st_ino;
}

int open_file(const std::string& path, bool create) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 && errno == ENOENT && create) {
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_CREAT | O_EXCL, 0644);
    if (fd < 0 && errno == EEXIST) fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  }
  return fd;
}

// Rows a user put in: in a table with a builtin column only the rows that are not built
// in count.
bool holds_data(sqlite3* db) {
  std::vector<std::string> tables;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db,
                         "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE "
                         "'sqlite_%'",
                         -1, &st, nullptr) != SQLITE_OK) {
    sqlite3_finalize(st);
    return true;  // unreadable: keep it
  }
  while (sqlite3_step(st) == SQLITE_ROW)
    tables.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
  sqlite3_finalize(st);
  for (const std::string& t : tables) {
    // Table names come from the store's own schema, quoted as identifiers: no user input.
    std::string quoted = "\"";
    for (char c : t) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    quoted += "\"";
    bool builtin = false;
    if (sqlite3_prepare_v2(db, ("SELECT 1 FROM pragma_table_info(?) WHERE name = 'builtin'"), -1,
                           &st, nullptr) == SQLITE_OK) {
      sqlite3_bind_text(st, 1, t.c_str(), -1, SQLITE_TRANSIENT);
      builtin = sqlite3_step(st) == SQLITE_ROW;
    }
    sqlite3_finalize(st);
    const std::string sql =
        "SELECT EXISTS (SELECT 1 FROM " + quoted + (builtin ? " WHERE NOT builtin)" : ")");
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK ||
        sqlite3_step(st) != SQLITE_ROW || sqlite3_column_int(st, 0) != 0) {
      sqlite3_finalize(st);
      return true;
    }
    sqlite3_finalize(st);
  }
  return false;
}

// POSIX drops every fcntl lock a process holds on a file when it closes any descriptor of
// that file, and SQLite's locks are fcntl locks. So this process keeps one descriptor (and
// flock) per store file, shared by all its Stores of that file, and closes it only when
// the last of them is gone (after SQLite has closed the file): a Store opened and closed
// beside another one of the same file never unlocks the other's transaction.
struct Held {
  int fd = -1;
  int users = 0;
};
std::mutex held_mu;
std::map<std::pair<dev_t, ino_t>, Held>& held() {
  static std::map<std::pair<dev_t, ino_t>, Held> m;
  return m;
}

std::optional<std::pair<dev_t, ino_t>> file_id(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return std::make_pair(st.st_dev, st.st_ino);
}

// On NFS, Linux emulates flock with a whole-file fcntl lock, which would conflict with
// SQLite's own byte-range locks of other processes: there the store is neither held nor
// ever removed (an empty store may stay behind a failed first write; SQLite's own advice
// is not to share a store over NFS anyway).
bool on_nfs(const std::string& path) {
  struct statfs fs {};
  constexpr decltype(fs.f_type) kNfsMagic = 0x6969;
  const std::string dir =
      path.find('/') == std::string::npos ? std::string(".") : path.substr(0, path.rfind('/') + 1);
  return ::statfs(dir.c_str(), &fs) == 0 && fs.f_type == kNfsMagic;
}

}  // namespace

FileHold FileHold::take(const std::string& path, bool create) {
  FileHold h;
  if (on_nfs(path)) return h;
  for (int attempt = 0; attempt < 16; ++attempt) {
    {
      std::lock_guard lock(held_mu);
      if (auto id = file_id(path)) {
        auto it = held().find(*id);
        if (it != held().end()) {
          ++it->second.users;
          h.id_ = *id;
          return h;
        }
      }
    }
    int fd = open_file(path, create);
    if (fd < 0) return h;  // SQLite reports why it cannot open the file
    while (::flock(fd, LOCK_SH) != 0 && errno == EINTR) {
    }
    std::lock_guard lock(held_mu);
    if (same_file(fd, path)) {
      struct stat st {};
      ::fstat(fd, &st);
      auto id = std::make_pair(st.st_dev, st.st_ino);
      auto [it, fresh] = held().try_emplace(id, Held{fd, 0});
      if (!fresh) ::close(fd);  // another thread got there first; its descriptor serves
      ++it->second.users;
      h.id_ = id;
      return h;
    }
    // Removed (and perhaps created again) while we waited: no Store of this process has
    // that file (it would be held), so closing it unlocks nothing; open what is there now.
    ::close(fd);
  }
  return h;
}

void FileHold::release() {
  if (!id_) return;
  std::lock_guard lock(held_mu);
  auto it = held().find(*id_);
  if (it != held().end() && --it->second.users == 0) {
    ::close(it->second.fd);
    held().erase(it);
  }
  id_.reset();
}

FileHold::~FileHold() {
  release();
}

FileHold::FileHold(FileHold&& o) noexcept : id_(std::exchange(o.id_, std::nullopt)) {}

FileHold& FileHold::operator=(FileHold&& o) noexcept {
  if (this != &o) {
    release();
    id_ = std::exchange(o.id_, std::nullopt);
  }
  return *this;
}

bool discard_if_empty(const std::string& path) {
  if (on_nfs(path)) return false;
  std::lock_guard lock(held_mu);
  if (auto id = file_id(path); !id || held().count(*id)) return false;  // open here
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  bool removed = false;
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0 && same_file(fd, path)) {
    sqlite3* db = nullptr;
    bool empty = false;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && st.st_size == 0) {
      empty = true;  // created, never written
    } else if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
      // Read-write, though it only reads: a read-only connection would leave the -wal and
      // -shm files it made behind when it closes (the last connection of a writer removes
      // them).
      empty = !holds_data(db);
    }
    if (db) sqlite3_close_v2(db);
    if (empty) {
      removed = ::unlink(path.c_str()) == 0;
      ::unlink((path + "-wal").c_str());
      ::unlink((path + "-shm").c_str());
    }
  }
  ::close(fd);
  return removed;
}

}  // namespace placekb::db
