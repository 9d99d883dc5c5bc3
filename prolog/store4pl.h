// The current store as the other foreign files see it: the calling Prolog thread's own
// connection to it (prolog/store4pl.cpp explains why each thread has one).
#pragma once

#include <SWI-Prolog.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "db/store.h"
#include "reasoner/query.h"

namespace placekb::pl {

// One thread's connection to one store. Read snapshots are *pinned*: starting an SQLite
// read transaction costs several system calls (WAL-index and file locks; 10-15 us on the
// virtual machines we measured), more than actor_pose's whole budget. So a connection
// keeps a db::ReadSnapshot (a stepped statement holding its read transaction open) and renews it
// when it is older than kPinRenewal at the start of a predicate call (refresh()). Consequences: a
// thread sees other connections' commits up to kPinRenewal late (WAL snapshot isolation, as ever,
// just a little longer), and a thread that stops querying keeps its snapshot, which holds back WAL
// checkpoints, until its next query, placekb_close or its exit. Writes (placekb_ingest) release the
// pin first (unpin()).
//
// REQUIRES: used by the thread that opened it only (db::Store is one thread per
// connection); cursors that outlive a call share it through a shared_ptr.
struct Connection {
  static constexpr auto kPinRenewal = std::chrono::milliseconds(20);

  // Opens path (db::Store::open's errors); create makes a missing file (not read-only).
  Connection(const std::string& path, bool read_only, bool create);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  void refresh();  // renews the pinned snapshot when it is older than kPinRenewal
  void unpin();    // releases the snapshot (and the pose reader's statements)

  db::Store store;
  reasoner::Session session;
  reasoner::PoseQuery poses;
  std::optional<db::ReadSnapshot> pin;  // see kPinRenewal (store4pl.cpp)

  // obj_type(-Instance, +Class): each class's answers (instance, logged type), read once
  // and kept while the stamp holds (knowrob4pl.cpp). semweb answers this from a hash;
  // SQLite pays a B-tree lookup per row, which made the subclass query 2x slower.
  struct TypeAnswers {
    db::ChangeStamp stamp;
    std::map<std::string, std::shared_ptr<const std::vector<std::pair<std::string, std::string>>>>
        by_class;
  } type_answers;
  std::chrono::steady_clock::time_point pinned_at{};
};

// The calling thread's connection to the current store, opened on first use and reopened
// when the current store changes, its snapshot refreshed. Raises
// existence_error(placekb_store, current) when no store is open. The reference stays valid
// for the whole foreign call; a cursor that outlives the call copies the shared_ptr.
const std::shared_ptr<Connection>& connection();

// The store of connection(), and the same kept alive by a shared_ptr (for per-thread
// state that must not outlive the connection it reads).
const db::Store& current_store();
std::shared_ptr<const db::Store> current_store_ptr();

// Before a write (placekb_ingest/2, placekb_learn/1): raises
// permission_error(modify, placekb_store, Handle), with a message naming the file, when the
// current store was opened read_only(true).
void require_writable(const Connection& conn);

// Puts the current store's `placekb_store` blob into t (t stays unbound when none is
// open), e.g. as the culprit of a permission error.
void put_current_handle(term_t t);

}  // namespace placekb::pl
