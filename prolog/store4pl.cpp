// Store handles, the current store and the per-thread connections (SPEC §6):
//   placekb_open(+File, +Options), placekb_close/0,1, placekb_current/1, placekb_use/1,
//   '$placekb_store_info'/4 (behind placekb_store_property/2) and '$placekb_statistics'/5
//   (behind placekb_statistics/1).
//
// Store handles. placekb_open/2 creates a `placekb_store` blob (a raw PL_blob_t: the
// 9.0.4 SWI-cpp2.h has no PlBlob). The blob owns a StoreHandle {path, read-only, id,
// open flag}, deleted by the blob's release hook when the atom is garbage collected.
// One handle is the *current store* (the only global), which the KnowRob-style
// predicates use; it is kept alive with PL_register_atom. Closing a handle only clears
// its open flag, so a stale handle raises existence_error instead of touching freed
// memory.
//
// Threads: per-thread connections. Each Prolog thread lazily opens its own db::Store
// (and statement pool and pose reader) on the current store's path the first time it
// queries, and reopens when the current store changes. We chose this over one
// mutex-serialized connection because (1) SQLite in WAL mode lets connections read in
// parallel, so 4 threads really run 4 queries at once; (2) a suspended nondeterministic
// cursor keeps an active statement for as long as its choice point lives, and with one
// shared connection every thread's open cursors would interleave on it, each step
// taking the lock; (3) db::Store is documented as one-thread-per-connection. Costs: one
// connection per querying thread, and a thread sees another thread's writes once they
// are committed (ordinary WAL snapshot semantics). ":memory:" is refused because each
// thread would see a different empty database.
//
// Cursors hold a shared_ptr to their thread's connection, so a cursor that outlives
// placekb_close (a choice point left behind) keeps working on the old connection and
// frees it when it is cut or exhausted.
#include "prolog/store4pl.h"

#include <SWI-Stream.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <optional>

#include "prolog/pl_install.h"
#include "prolog/pl_support.h"

namespace placekb::pl {

// ---- connections ------------------------------------------------------------------

Connection::Connection(const std::string& path, bool read_only, bool create)
    // Memory-mapped reads avoid a pread per page on the pose chunks' overflow pages.
    : store(db::Store::open(path, db::OpenOptions{.read_only = read_only,
                                                  .create = create && !read_only,
                                                  .mmap_bytes = int64_t{256} << 20})),
      session(store),
      poses(store) {}

Connection::~Connection() {
  pin.reset();
}

void Connection::refresh() {
  auto now = std::chrono::steady_clock::now();
  if (pin && now - pinned_at < kPinRenewal) return;
  unpin();
  pin.emplace(store);
  pinned_at = now;
}

void Connection::unpin() {
  poses.release();
  pin.reset();
}

namespace {

// ---- handles ----------------------------------------------------------------------

struct StoreHandle {
  std::string path;
  bool read_only = false;
  uint64_t id = 0;
  std::atomic<bool> open{true};
};

int release_store(atom_t a) {
  delete static_cast<StoreHandle*>(PL_blob_data(a, nullptr, nullptr));
  return TRUE;
}

int write_store(IOSTREAM* s, atom_t a, int /*flags*/) {
  auto* h = static_cast<StoreHandle*>(PL_blob_data(a, nullptr, nullptr));
  Sfprintf(s, "<placekb_store>(%p)", static_cast<void*>(h));
  return TRUE;
}

PL_blob_t store_blob = {
    PL_BLOB_MAGIC,
    PL_BLOB_UNIQUE | PL_BLOB_NOCOPY,
    "placekb_store",
    release_store,
    nullptr,  // compare: by address
    write_store,
    nullptr,  // acquire
    nullptr,  // save
    nullptr,  // load
    0,
    {},
    0,
    0,
    nullptr,
    0,
};

std::mutex g_mutex;  // guards g_current, g_current_atom
StoreHandle* g_current = nullptr;
atom_t g_current_atom = 0;
std::atomic<uint64_t> g_next_id{1};

struct ThreadConnection {
  uint64_t id = 0;
  std::shared_ptr<Connection> conn;
};
thread_local ThreadConnection tl_conn;

struct CurrentInfo {
  std::string path;
  bool read_only;
  uint64_t id;
};

std::optional<CurrentInfo> current_info() {
  std::lock_guard lock(g_mutex);
  if (!g_current || !g_current->open.load()) return std::nullopt;
  return CurrentInfo{g_current->path, g_current->read_only, g_current->id};
}

StoreHandle* get_handle(term_t t, atom_t* atom = nullptr) {
  void* data = nullptr;
  PL_blob_t* type = nullptr;
  require_bound(t);
  if (!PL_get_blob(t, &data, nullptr, &type) || type != &store_blob) {
    throw_type_error("placekb_store", t);
  }
  if (atom && !PL_get_atom(t, atom)) throw_type_error("placekb_store", t);
  return static_cast<StoreHandle*>(data);
}

// Makes h (blob atom a) the current store; REQUIRES g_mutex held.
void set_current_locked(StoreHandle* h, atom_t a) {
  if (g_current_atom) PL_unregister_atom(g_current_atom);
  if (a) PL_register_atom(a);
  g_current = h;
  g_current_atom = a;
}

// Resident set size from /proc/self/statm (pages), 0 when unreadable.
int64_t resident_set_bytes() {
  int64_t rss = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    long size = 0, resident = 0;
    if (std::fscanf(f, "%ld %ld", &size, &resident) == 2) {
      rss = static_cast<int64_t>(resident) * sysconf(_SC_PAGESIZE);
    }
    std::fclose(f);
  }
  return rss;
}

// ---- the predicates ---------------------------------------------------------------

// The connection of placekb_open/2, its errors as terms about File (the term t):
//   missing file (or directory to create it in) -> existence_error(placekb_store, File)
//   a directory                                 -> domain_error(placekb_store_file, File)
//   may not write it (read-write open)          -> permission_error(open, placekb_store, File)
//   anything else (no SQLite file, damaged, a newer schema) -> placekb_error(Msg)
// each with db::Store::open's message, which names the file, in the context.
std::shared_ptr<Connection> open_connection(term_t t, const std::string& path, bool ro,
                                            bool create) {
  try {
    return std::make_shared<Connection>(path, ro, create);
  } catch (const Error& e) {
    switch (e.kind()) {
      case Error::Kind::NotFound:
        throw_existence_error("placekb_store", t, e.what());
      case Error::Kind::InvalidArgument:
        throw_domain_error("placekb_store_file", t, e.what());
      case Error::Kind::Permission:
        throw_permission_error("open", "placekb_store", t, e.what());
      default:
        throw;
    }
  }
}

// placekb_open(+File, +Options): read_only(Bool), create(Bool), handle(-Handle).
foreign_t pl_open(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    enum { kReadOnly, kCreate, kHandle };
    static const OptionNames names{"read_only", "create", "handle"};
    const OptionValues opt = read_options(a0 + 1, names);
    std::string path = get_must_be_text(a0);
    bool ro = opt.has(kReadOnly) && get_bool(opt[kReadOnly]);
    bool create = opt.has(kCreate) && get_bool(opt[kCreate]);
    if (path.empty() || path == ":memory:" || path.starts_with("file::memory:")) {
      throw_domain_error("placekb_store_file", a0);
    }
    // Open here first so that errors (missing file, newer schema) surface at open.
    auto conn = open_connection(a0, path, ro, create);
    auto* h = new StoreHandle;
    h->path = path;
    h->read_only = ro;
    h->id = g_next_id.fetch_add(1);
    term_t blob = PL_new_term_ref();
    if (!PL_put_blob(blob, h, sizeof(StoreHandle), &store_blob)) {
      delete h;
      throw Raised{};
    }
    atom_t a = 0;
    if (!PL_get_atom(blob, &a)) throw Raised{};
    {
      std::lock_guard lock(g_mutex);
      set_current_locked(h, a);
    }
    tl_conn = {h->id, std::move(conn)};
    return !opt.has(kHandle) || check(PL_unify(opt[kHandle], blob));
  });
}

// placekb_close: closes the current store (succeeds when none is open).
foreign_t pl_close0(term_t, int, control_t ctx) {
  return guarded(ctx, [&] {
    {
      std::lock_guard lock(g_mutex);
      if (g_current) g_current->open = false;
      set_current_locked(nullptr, 0);
    }
    tl_conn = {};
    return true;
  });
}

// placekb_close(+Handle)
foreign_t pl_close1(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    StoreHandle* h = get_handle(a0);
    h->open = false;
    {
      std::lock_guard lock(g_mutex);
      if (g_current == h) set_current_locked(nullptr, 0);
    }
    if (tl_conn.id == h->id) tl_conn = {};
    return true;
  });
}

// placekb_current(-Handle)
foreign_t pl_current(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    term_t t = PL_new_term_ref();
    put_current_handle(t);
    if (PL_is_variable(t)) throw_existence_error("placekb_store", "current");
    return check(PL_unify(a0, t));
  });
}

// placekb_use(+Handle): makes an open handle the current store.
foreign_t pl_use(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    atom_t a = 0;
    StoreHandle* h = get_handle(a0, &a);
    if (!h->open) throw_existence_error("placekb_store", a0);
    std::lock_guard lock(g_mutex);
    if (g_current != h) set_current_locked(h, a);
    return true;
  });
}

// '$placekb_store_info'(+Handle, -Path, -ReadOnly, -Open)
foreign_t pl_store_info(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    StoreHandle* h = get_handle(a0);
    return unify_atom(a0 + 1, h->path) && unify_atom(a0 + 2, h->read_only ? "true" : "false") &&
           unify_atom(a0 + 3, h->open ? "true" : "false");
  });
}

// '$placekb_statistics'(-OpenCursors, -Statements, -Pooled, -SqliteMemory, -Rss)
foreign_t pl_statistics(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    int64_t stmts = 0, pooled = 0;
    if (tl_conn.conn) {
      stmts = static_cast<int64_t>(tl_conn.conn->store.prepared_statements());
      pooled = static_cast<int64_t>(tl_conn.conn->session.pooled_statements());
    }
    return unify_int64(a0, open_cursors().load()) && unify_int64(a0 + 1, stmts) &&
           unify_int64(a0 + 2, pooled) && unify_int64(a0 + 3, db::Store::memory_used()) &&
           unify_int64(a0 + 4, resident_set_bytes());
  });
}

}  // namespace

// ---- store4pl.h -------------------------------------------------------------------

const std::shared_ptr<Connection>& connection() {
  auto info = current_info();
  if (!info) {
    tl_conn = {};
    throw_existence_error("placekb_store", "current");
  }
  if (tl_conn.id != info->id || !tl_conn.conn) {
    tl_conn.conn.reset();
    // Never creates: placekb_open/2 made the file, and one deleted since is an error.
    tl_conn.conn = std::make_shared<Connection>(info->path, info->read_only, false);
    tl_conn.id = info->id;
  }
  tl_conn.conn->refresh();
  return tl_conn.conn;
}

const db::Store& current_store() {
  return connection()->store;
}

std::shared_ptr<const db::Store> current_store_ptr() {
  std::shared_ptr<Connection> c = connection();
  return std::shared_ptr<const db::Store>(c, &c->store);
}

void require_writable(const Connection& conn) {
  if (!conn.store.read_only()) return;
  term_t culprit = PL_new_term_ref();
  put_current_handle(culprit);
  throw_permission_error(
      "modify", "placekb_store", culprit,
      "cannot write store '" + conn.store.path() + "': it is open with read_only(true)");
}

void put_current_handle(term_t t) {
  std::lock_guard lock(g_mutex);
  if (g_current && g_current->open && g_current_atom) PL_put_atom(t, g_current_atom);
}

void install_store() {
  register_predicates({
      {"placekb_open", 2, pl_open, kDet},
      {"placekb_close", 0, pl_close0, kDet},
      {"placekb_close", 1, pl_close1, kDet},
      {"placekb_current", 1, pl_current, kDet},
      {"placekb_use", 1, pl_use, kDet},
      {"$placekb_store_info", 4, pl_store_info, kDet, "placekb_store_property", 2},
      {"$placekb_statistics", 5, pl_statistics, kDet, "placekb_statistics", 1},
  });
}

}  // namespace placekb::pl
