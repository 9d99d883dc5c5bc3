// The store file's placekb-level lock, and removing an empty store a failed command made.
//
// Every Store open holds a shared flock(2) on its file for as long as it is open (SQLite's
// own locks are fcntl byte ranges, held only inside transactions, so they cannot say "no
// one has this file open"). A command that created the store and then failed removes the
// file only when it can take the lock exclusively (no other placekb process or connection
// has the store open) and the store holds no data, so two first ingests racing on a new
// store never lose one another's episodes (SPEC section 11: no empty store is left by a
// failed first write, and nothing is lost).
#pragma once

#include <sys/types.h>
#include <optional>
#include <string>
#include <utility>

namespace placekb::db {

// A shared lock on the store file, taken before SQLite opens it. It makes sure the path
// names the file it locked (a store removed and created again between open and lock is
// opened again). In-memory stores and files this process cannot open hold nothing.
class FileHold {
 public:
  FileHold() = default;
  // Creates the file (empty, as SQLite would) when create is set and it does not exist.
  static FileHold take(const std::string& path, bool create);
  ~FileHold();
  FileHold(FileHold&& o) noexcept;
  FileHold& operator=(FileHold&& o) noexcept;
  FileHold(const FileHold&) = delete;
  FileHold& operator=(const FileHold&) = delete;

 private:
  void release();
  std::optional<std::pair<dev_t, ino_t>> id_;  // the file's entry in the process's table
};

// Removes the store at path (with its -wal and -shm files) when nobody has it open and it
// holds nothing but the rows every new store starts with (built-in aliases, footprints and
// classes). Returns whether it removed it.
bool discard_if_empty(const std::string& path);

}  // namespace placekb::db
