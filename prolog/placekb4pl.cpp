// placekb4pl: the foreign half of library(placekb) (prolog/placekb.pl documents the
// predicates; SPEC §6 is the contract).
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
#include <SWI-Stream.h>

#include "prolog/pl_support.h"

#include <sqlite3.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <mutex>

#include "ingest/ingest.h"
#include "reasoner/placements.h"
#include "reasoner/query.h"

namespace placekb::pl {

namespace {

// ---- handles and connections ------------------------------------------------------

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

// One thread's connection. Read snapshots are *pinned*: starting an SQLite read
// transaction costs several system calls (WAL-index and file locks; 10-15 us on the
// virtual machines we measured), more than actor_pose's whole budget. So a connection
// keeps one statement stepped (which holds its read transaction open) and renews it
// when it is older than kPinRenewal at the start of a predicate call. Consequences: a
// thread sees other connections' commits up to kPinRenewal late (WAL snapshot
// isolation, as ever, just a little longer), and a thread that stops querying keeps
// its snapshot, which holds back WAL checkpoints, until its next query, placekb_close
// or its exit. Writes (placekb_ingest) release the pin first.
constexpr auto kPinRenewal = std::chrono::milliseconds(20);

struct Connection {
  Connection(const std::string& path, bool read_only)
      : store(db::Store::open(path, db::OpenOptions{.read_only = read_only, .create = !read_only})),
        session(store),
        poses(store) {
    // Memory-mapped reads avoid a pread per page on the pose chunks' overflow pages.
    store.exec("PRAGMA mmap_size = 268435456");
    pin = store.prepare("SELECT 1 FROM sqlite_schema");
  }
  ~Connection() { pin = db::Statement(); }

  void refresh() {
    auto now = std::chrono::steady_clock::now();
    if (pinned && now - pinned_at < kPinRenewal) return;
    unpin();
    pinned = pin.step();
    pinned_at = now;
  }
  void unpin() {
    poses.release();
    sqlite3_reset(pin.get());
    pinned = false;
  }

  db::Store store;
  reasoner::Session session;
  reasoner::PoseQuery poses;
  db::Statement pin;
  bool pinned = false;
  std::chrono::steady_clock::time_point pinned_at{};
};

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

const std::shared_ptr<Connection>& connection() {
  auto info = current_info();
  if (!info) {
    tl_conn = {};
    throw_existence_error("placekb_store", "current");
  }
  if (tl_conn.id != info->id || !tl_conn.conn) {
    tl_conn.conn.reset();
    tl_conn.conn = std::make_shared<Connection>(info->path, info->read_only);
    tl_conn.id = info->id;
  }
  tl_conn.conn->refresh();
  return tl_conn.conn;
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

// Clears the current store; REQUIRES g_mutex held.
void clear_current_locked() {
  if (g_current_atom) PL_unregister_atom(g_current_atom);
  g_current = nullptr;
  g_current_atom = 0;
}

// A cursor together with the connection it reads from (destroyed after the cursor) and
// which of the predicate's arguments were bound on entry (pushed into SQL, so not
// unified again: a bound knowrob:'Bowl' matched class Bowl in SQL).
//
// Columns whose values repeat from row to row (episode, type) go through an AtomCache,
// which saves the atom-table lookup of PL_unify_chars when the text is the previous
// row's.
struct AtomCache {
  AtomCache() = default;
  AtomCache(const AtomCache&) = delete;
  AtomCache& operator=(const AtomCache&) = delete;
  ~AtomCache() {
    if (atom) PL_unregister_atom(atom);
  }
  bool unify(term_t t, std::string_view s) {
    if (!atom || s != text) {
      atom_t a = PL_new_atom_mbchars(REP_UTF8, s.size(), s.data());
      if (!a) throw Raised{};
      if (atom) PL_unregister_atom(atom);
      atom = a;  // PL_new_atom_* returns a registered reference
      text.assign(s);
    }
    return check(PL_unify_atom(t, atom));
  }
  std::string text;
  atom_t atom = 0;
};

template <class C>
struct Held {
  template <class F>
  Held(std::shared_ptr<Connection> c, const F& filter)
      : conn(std::move(c)), cursor(conn->session, filter) {}
  bool next() { return cursor.next(); }
  std::shared_ptr<Connection> conn;
  C cursor;
  std::array<bool, 6> bound{};
  std::array<AtomCache, 2> cache;  // [0] episode, [1] type or class
};

bool bound(term_t t) {
  return !PL_is_variable(t);
}

template <class C, class F>
std::unique_ptr<Held<C>> hold(const F& filter, term_t a0, int arity) {
  auto h = std::make_unique<Held<C>>(connection(), filter);
  for (int i = 0; i < arity && i < 6; ++i) h->bound[i] = bound(a0 + i);
  return h;
}

// Unifies t with text unless it was bound on entry.
bool out_atom(const std::array<bool, 6>& b, term_t a0, int i, std::string_view s) {
  return b[i] || unify_atom(a0 + i, s);
}
bool out_atom(const std::array<bool, 6>& b, term_t a0, int i, std::string_view s,
              AtomCache& cache) {
  return b[i] || cache.unify(a0 + i, s);
}

// ---- store management -------------------------------------------------------------

// '$placekb_open'(+File, +ReadOnly, -Handle)
foreign_t pl_open(term_t a0, int, control_t) {
  return guarded([&] {
    std::string path = get_text(a0);
    bool ro = get_bool(a0 + 1);
    if (path.empty() || path == ":memory:" || path.starts_with("file::memory:")) {
      throw_domain_error("placekb_store_file", a0);
    }
    // Open here first so that errors (missing file, newer schema) surface at open.
    auto conn = std::make_shared<Connection>(path, ro);
    auto* h = new StoreHandle;
    h->path = path;
    h->read_only = ro;
    h->id = g_next_id.fetch_add(1);
    term_t tmp = PL_new_term_ref();
    if (!PL_put_blob(tmp, h, sizeof(StoreHandle), &store_blob)) {
      delete h;
      throw Raised{};
    }
    atom_t a = 0;
    if (!PL_get_atom(tmp, &a)) throw Raised{};
    {
      std::lock_guard lock(g_mutex);
      clear_current_locked();
      PL_register_atom(a);
      g_current = h;
      g_current_atom = a;
    }
    tl_conn = {h->id, std::move(conn)};
    return check(PL_unify(a0 + 2, tmp));
  });
}

// placekb_close: closes the current store (succeeds when none is open).
foreign_t pl_close0(term_t, int, control_t) {
  return guarded([&] {
    {
      std::lock_guard lock(g_mutex);
      if (g_current) g_current->open = false;
      clear_current_locked();
    }
    tl_conn = {};
    return true;
  });
}

// placekb_close(+Handle)
foreign_t pl_close1(term_t a0, int, control_t) {
  return guarded([&] {
    StoreHandle* h = get_handle(a0);
    h->open = false;
    {
      std::lock_guard lock(g_mutex);
      if (g_current == h) clear_current_locked();
    }
    if (tl_conn.id == h->id) tl_conn = {};
    return true;
  });
}

// placekb_current(-Handle)
foreign_t pl_current(term_t a0, int, control_t) {
  return guarded([&] {
    atom_t a = 0;
    {
      std::lock_guard lock(g_mutex);
      if (g_current && g_current->open) {
        a = g_current_atom;
        PL_register_atom(a);  // keep it alive until unified
      }
    }
    if (!a) throw_existence_error("placekb_store", "current");
    bool ok = PL_unify_atom(a0, a);
    PL_unregister_atom(a);
    return check(ok);
  });
}

// placekb_use(+Handle): makes an open handle the current store.
foreign_t pl_use(term_t a0, int, control_t) {
  return guarded([&] {
    atom_t a = 0;
    StoreHandle* h = get_handle(a0, &a);
    if (!h->open) throw_existence_error("placekb_store", a0);
    std::lock_guard lock(g_mutex);
    if (g_current != h) {
      clear_current_locked();
      PL_register_atom(a);
      g_current = h;
      g_current_atom = a;
    }
    return true;
  });
}

// '$placekb_store_info'(+Handle, -Path, -ReadOnly, -Open)
foreign_t pl_store_info(term_t a0, int, control_t) {
  return guarded([&] {
    StoreHandle* h = get_handle(a0);
    return unify_atom(a0 + 1, h->path) && unify_atom(a0 + 2, h->read_only ? "true" : "false") &&
           unify_atom(a0 + 3, h->open ? "true" : "false");
  });
}

// '$placekb_statistics'(-OpenCursors, -Statements, -Pooled, -SqliteMemory, -Rss)
foreign_t pl_statistics(term_t a0, int, control_t) {
  return guarded([&] {
    int64_t stmts = 0, pooled = 0;
    if (tl_conn.conn) {
      sqlite3* db = tl_conn.conn->store.handle();
      for (sqlite3_stmt* s = sqlite3_next_stmt(db, nullptr); s; s = sqlite3_next_stmt(db, s)) {
        ++stmts;
      }
      pooled = static_cast<int64_t>(tl_conn.conn->session.pooled_statements());
    }
    // Resident set size from /proc/self/statm (pages).
    int64_t rss = 0;
    if (FILE* f = std::fopen("/proc/self/statm", "r")) {
      long size = 0, resident = 0;
      if (std::fscanf(f, "%ld %ld", &size, &resident) == 2) {
        rss = static_cast<int64_t>(resident) * sysconf(_SC_PAGESIZE);
      }
      std::fclose(f);
    }
    return unify_int64(a0, open_cursors().load()) && unify_int64(a0 + 1, stmts) &&
           unify_int64(a0 + 2, pooled) && unify_int64(a0 + 3, sqlite3_memory_used()) &&
           unify_int64(a0 + 4, rss);
  });
}

// '$placekb_ingest'(+Paths, +Kitchen, +Human, +Context, +Table, +Replace, +KeepGoing, -Report)
foreign_t pl_ingest(term_t a0, int, control_t) {
  return guarded([&] {
    std::vector<std::string> paths = get_text_list(a0);
    ingest::Options opts;
    opts.kitchen = get_text(a0 + 1);
    opts.human = get_text(a0 + 2);
    opts.context = get_text(a0 + 3);
    opts.table = get_text(a0 + 4);
    opts.replace = get_bool(a0 + 5);
    opts.keep_going = get_bool(a0 + 6);
    const auto& conn = connection();
    if (conn->store.read_only()) {
      term_t culprit = PL_new_term_ref();
      {
        std::lock_guard lock(g_mutex);
        if (g_current_atom) PL_put_atom(culprit, g_current_atom);
      }
      throw_permission_error("modify", "placekb_store", culprit);
    }
    conn->unpin();
    opts.before_commit = [](const db::Store& s, int64_t id) {
      reasoner::extract_placements(s, id);
    };
    ingest::Report report = ingest::ingest_paths(conn->store, paths, opts);
    reasoner::refresh_placements(conn->store);

    term_t list = PL_copy_term_ref(a0 + 7);
    term_t head = PL_new_term_ref();
    term_t status = PL_new_term_ref();
    functor_t f_episode = PL_new_functor(PL_new_atom("episode"), 4);
    functor_t f_failed = PL_new_functor(PL_new_atom("failed"), 1);
    for (const auto& ep : report.episodes) {
      const char* s = "added";
      switch (ep.status) {
        case ingest::EpisodeResult::Status::Added:
          s = "added";
          break;
        case ingest::EpisodeResult::Status::Unchanged:
          s = "unchanged";
          break;
        case ingest::EpisodeResult::Status::Replaced:
          s = "replaced";
          break;
        case ingest::EpisodeResult::Status::Failed:
          s = nullptr;
          break;
      }
      if (s) {
        check(PL_put_atom_chars(status, s));
      } else {
        term_t msg = PL_new_term_ref();
        check(PL_put_chars(msg, PL_STRING | REP_UTF8, ep.error.size(), ep.error.data()));
        check(PL_cons_functor(status, f_failed, msg));
      }
      if (!check(PL_unify_list(list, head, list)) ||
          !check(PL_unify_term(head, PL_FUNCTOR, f_episode, PL_UTF8_CHARS, ep.name.c_str(), PL_TERM,
                               status, PL_INT64, static_cast<int64_t>(ep.events), PL_INT64,
                               static_cast<int64_t>(ep.samples)))) {
        return false;
      }
    }
    return check(PL_unify_nil(list));
  });
}

// ---- KnowRob-style queries -----------------------------------------------------------

// ep_inst(?Episode)
foreign_t pl_ep_inst(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EpisodeCursor>;
  return nondet<H>(
      ctx, [&] { return hold<reasoner::EpisodeCursor>(get_opt_text(a0), a0, arity); },
      [&](H& h) { return out_atom(h.bound, a0, 0, h.cursor.name()); });
}

// ep_start_end_time(?Episode, ?Start, ?End)
foreign_t pl_ep_start_end_time(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EpisodeCursor>;
  return nondet<H>(
      ctx,
      [&] {
        get_opt_number(a0 + 1);  // type check
        get_opt_number(a0 + 2);
        return hold<reasoner::EpisodeCursor>(get_opt_text(a0), a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.name()) &&
               unify_opt_float(a0 + 1, h.cursor.start()) && unify_opt_float(a0 + 2, h.cursor.end());
      });
}

// u_occurs(?Episode, ?Event, ?Start, ?End) and u_occurs(?Episode, ?Event, ?Type, ?Start, ?End)
foreign_t pl_u_occurs(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::EventCursor>;
  const int ti = arity == 5 ? 2 : -1;  // type argument
  const int si = arity == 5 ? 3 : 2;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::EventFilter f;
        f.episode = get_opt_text(a0);
        f.event = get_opt_text(a0 + 1);
        if (ti >= 0) f.type = get_opt_type(a0 + ti);
        f.start = get_opt_number(a0 + si);
        f.end = get_opt_number(a0 + si + 1);
        return hold<reasoner::EventCursor>(f, a0, arity);
      },
      [&](H& h) {
        const auto& c = h.cursor;
        return out_atom(h.bound, a0, 0, c.episode(), h.cache[0]) &&
               out_atom(h.bound, a0, 1, c.name()) &&
               (ti < 0 || out_atom(h.bound, a0, ti, c.type(), h.cache[1])) &&
               unify_opt_float(a0 + si, c.start()) && unify_opt_float(a0 + si + 1, c.end());
      });
}

// event_type(?Event, ?Type)
foreign_t pl_event_type(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::TypeCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::TypeFilter f;
        f.instance = get_opt_text(a0);
        f.type = get_opt_type(a0 + 1);
        f.entities = false;
        return hold<reasoner::TypeCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.instance()) &&
               out_atom(h.bound, a0, 1, h.cursor.type(), h.cache[1]);
      });
}

// obj_type(?Instance, ?Type)
foreign_t pl_obj_type(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::TypeCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::TypeFilter f;
        f.instance = get_opt_text(a0);
        f.type = get_opt_type(a0 + 1);
        return hold<reasoner::TypeCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.instance()) &&
               out_atom(h.bound, a0, 1, h.cursor.type(), h.cache[1]);
      });
}

// Participant predicates: (?Event, ?Entity) or (?Event, ?EntityClass).
template <reasoner::Role R, bool ByClass>
foreign_t pl_participant(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::ParticipantCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::ParticipantFilter f;
        f.role = R;
        f.event = get_opt_text(a0);
        if (ByClass) {
          f.classes_only = true;
          f.entity_class = get_opt_type(a0 + 1);
        } else {
          f.entity = get_opt_text(a0 + 1);
        }
        return hold<reasoner::ParticipantCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.event()) &&
               (ByClass ? out_atom(h.bound, a0, 1, h.cursor.entity_class(), h.cache[1])
                        : out_atom(h.bound, a0, 1, h.cursor.entity()));
      });
}

// in_contact(?Event, ?A, ?B)
foreign_t pl_in_contact(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::ContactCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::ContactFilter f;
        f.event = get_opt_text(a0);
        f.a = get_opt_text(a0 + 1);
        f.b = get_opt_text(a0 + 2);
        return hold<reasoner::ContactCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.event()) &&
               out_atom(h.bound, a0, 1, h.cursor.a()) && out_atom(h.bound, a0, 2, h.cursor.b());
      });
}

// supported_by(?Object, ?Surface, ?Start, ?End)
foreign_t pl_supported_by(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::SupportCursor>;
  return nondet<H>(
      ctx,
      [&] {
        reasoner::SupportFilter f;
        f.object = get_opt_text(a0);
        f.surface = get_opt_text(a0 + 1);
        f.start = get_opt_number(a0 + 2);
        f.end = get_opt_number(a0 + 3);
        return hold<reasoner::SupportCursor>(f, a0, arity);
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.object()) &&
               out_atom(h.bound, a0, 1, h.cursor.surface()) &&
               unify_opt_float(a0 + 2, h.cursor.start()) && unify_opt_float(a0 + 3, h.cursor.end());
      });
}

// Resolves (Episode, Actor) for actor_pose/actor_traj, with ISO existence errors.
int64_t actor_pk(Connection& c, term_t ep, term_t actor) {
  std::string e = get_text(ep);
  std::string a = get_text(actor);
  auto l = c.poses.lookup(e, a);
  if (!l.episode_found) throw_existence_error("episode", ep);
  if (!l.pk) throw_existence_error("actor", actor);
  return *l.pk;
}

bool unify_pose(term_t t, const db::PoseSample& s) {
  const double v[7] = {s.x, s.y, s.z, s.qx, s.qy, s.qz, s.qw};
  return unify_float_list(t, v);
}

// actor_pose(+Episode, +Actor, +Time, -[X,Y,Z,QX,QY,QZ,QW])
foreign_t pl_actor_pose(term_t a0, int, control_t) {
  return guarded([&] {
    const auto& conn = connection();
    double t = get_number(a0 + 2);
    int64_t pk = actor_pk(*conn, a0, a0 + 1);
    auto s = conn->poses.at(pk, t);
    return s && unify_pose(a0 + 3, *s);
  });
}

// actor_traj(+Episode, +Actor, +Start, +End, +DT, -[pose(T, [X,...,QW]), ...])
foreign_t pl_actor_traj(term_t a0, int, control_t) {
  return guarded([&] {
    const auto& conn = connection();
    double start = get_number(a0 + 2);
    double end = get_number(a0 + 3);
    double dt = get_number(a0 + 4);
    if (!(dt > 0)) throw_domain_error("positive_number", a0 + 4);
    int64_t pk = actor_pk(*conn, a0, a0 + 1);
    auto samples = conn->poses.trajectory(pk, start, end, dt);
    term_t list = PL_copy_term_ref(a0 + 5);
    term_t head = PL_new_term_ref();
    term_t pose = PL_new_term_ref();
    functor_t f_pose = PL_new_functor(PL_new_atom("pose"), 2);
    for (const auto& s : samples) {
      PL_put_variable(pose);
      if (!check(PL_unify_list(list, head, list)) || !unify_pose(pose, s) ||
          !check(PL_unify_term(head, PL_FUNCTOR, f_pose, PL_FLOAT, s.t, PL_TERM, pose))) {
        return false;
      }
    }
    return check(PL_unify_nil(list));
  });
}

// placement(?Episode, ?Object, ?Type, -storage(S,X,Y,Yaw), -destination(S,X,Y,Yaw), ?Arm)
struct PlacementCursor : RowCursor<reasoner::Placement> {
  std::array<bool, 6> bound{};
};

bool unify_location(term_t t, const char* name, const std::optional<std::string>& surface,
                    const std::optional<Pose2D>& pose) {
  term_t args = PL_new_term_refs(4);
  if (!unify_opt_atom(args, surface)) return false;
  if (!unify_opt_float(args + 1, pose ? std::optional(pose->x) : std::nullopt) ||
      !unify_opt_float(args + 2, pose ? std::optional(pose->y) : std::nullopt) ||
      !unify_opt_float(args + 3, pose ? std::optional(pose->yaw) : std::nullopt)) {
    return false;
  }
  term_t c = PL_new_term_ref();
  check(PL_cons_functor_v(c, PL_new_functor(PL_new_atom(name), 4), args));
  return check(PL_unify(t, c));
}

foreign_t pl_placement(term_t a0, int arity, control_t ctx) {
  return nondet<PlacementCursor>(
      ctx,
      [&] {
        reasoner::PlacementFilter f;
        f.episode = get_opt_text(a0);
        auto object = get_opt_text(a0 + 1);
        f.type = get_opt_type(a0 + 2);
        auto arm = get_opt_text(a0 + 5);
        const auto& conn = connection();
        auto c = std::make_unique<PlacementCursor>();
        for (auto& p : reasoner::list_placements(conn->store, f)) {
          if (object && p.object != *object) continue;
          if (arm && p.arm != *arm) continue;
          c->rows.push_back(std::move(p));
        }
        for (int i = 0; i < arity; ++i) c->bound[i] = bound(a0 + i);
        return c;
      },
      [&](PlacementCursor& c) {
        const auto& p = c.row();
        auto nil_if_empty = [](const std::string& s) {
          return s.empty() ? std::optional<std::string>() : std::optional<std::string>(s);
        };
        return (c.bound[0] || unify_opt_atom(a0, nil_if_empty(p.episode))) &&
               (c.bound[1] || unify_opt_atom(a0 + 1, nil_if_empty(p.object))) &&
               (c.bound[2] || unify_atom(a0 + 2, p.type)) &&
               unify_location(a0 + 3, "storage", p.from_location, p.from) &&
               unify_location(a0 + 4, "destination", p.to_location, p.to) &&
               (c.bound[5] || unify_opt_atom(a0 + 5, nil_if_empty(p.arm)));
      });
}

}  // namespace

// ---- pl_support.h definitions -------------------------------------------------------

std::atomic<long>& open_cursors() {
  static std::atomic<long> n{0};
  return n;
}

const db::Store& current_store() {
  return connection()->store;
}

std::shared_ptr<const db::Store> current_store_ptr() {
  std::shared_ptr<Connection> c = connection();
  return std::shared_ptr<const db::Store>(c, &c->store);
}

void require_bound(term_t t) {
  if (PL_is_variable(t)) {
    PL_instantiation_error(t);
    throw Raised{};
  }
}
void throw_type_error(const char* expected, term_t culprit) {
  PL_type_error(expected, culprit);
  throw Raised{};
}
void throw_domain_error(const char* domain, term_t culprit) {
  PL_domain_error(domain, culprit);
  throw Raised{};
}
void throw_existence_error(const char* type, term_t culprit) {
  PL_existence_error(type, culprit);
  throw Raised{};
}
void throw_existence_error(const char* type, std::string_view name) {
  term_t t = PL_new_term_ref();
  if (!t || !PL_put_chars(t, PL_ATOM | REP_UTF8, name.size(), name.data())) throw Raised{};
  throw_existence_error(type, t);
}
void throw_permission_error(const char* action, const char* type, term_t culprit) {
  PL_permission_error(action, type, culprit);
  throw Raised{};
}

namespace {
// error(Formal, context(_, Message))
foreign_t raise_formal(term_t formal, std::string_view message) {
  term_t ex = PL_new_term_ref();
  term_t msg = PL_new_term_ref();
  if (!ex || !msg || !PL_put_chars(msg, PL_STRING | REP_UTF8, message.size(), message.data()) ||
      !PL_unify_term(ex, PL_FUNCTOR_CHARS, "error", 2, PL_TERM, formal, PL_FUNCTOR_CHARS, "context",
                     2, PL_VARIABLE, PL_TERM, msg)) {
    return FALSE;
  }
  return PL_raise_exception(ex);
}
}  // namespace

void throw_placekb_error(std::string_view message) {
  term_t formal = PL_new_term_ref();
  term_t msg = PL_new_term_ref();
  if (formal && msg && PL_put_chars(msg, PL_STRING | REP_UTF8, message.size(), message.data()) &&
      PL_unify_term(formal, PL_FUNCTOR_CHARS, "placekb_error", 1, PL_TERM, msg)) {
    raise_formal(formal, message);
  }
  throw Raised{};
}

foreign_t raise_error(const Error& e) {
  term_t formal = PL_new_term_ref();
  term_t msg = PL_new_term_ref();
  std::string_view m = e.what();
  if (!formal || !msg || !PL_put_chars(msg, PL_STRING | REP_UTF8, m.size(), m.data())) {
    return FALSE;
  }
  int ok = 0;
  switch (e.kind()) {
    case Error::Kind::NotFound:
      ok = PL_unify_term(formal, PL_FUNCTOR_CHARS, "existence_error", 2, PL_CHARS, "placekb_object",
                         PL_TERM, msg);
      break;
    case Error::Kind::InvalidArgument:
      ok = PL_unify_term(formal, PL_FUNCTOR_CHARS, "domain_error", 2, PL_CHARS, "placekb_argument",
                         PL_TERM, msg);
      break;
    case Error::Kind::TypeMismatch:
      ok = PL_unify_term(formal, PL_FUNCTOR_CHARS, "type_error", 2, PL_CHARS, "placekb_value",
                         PL_TERM, msg);
      break;
    case Error::Kind::Permission:
      ok = PL_unify_term(formal, PL_FUNCTOR_CHARS, "permission_error", 3, PL_CHARS, "access",
                         PL_CHARS, "placekb_store", PL_TERM, msg);
      break;
    default:
      ok = PL_unify_term(formal, PL_FUNCTOR_CHARS, "placekb_error", 1, PL_TERM, msg);
      break;
  }
  if (!ok) return FALSE;
  return raise_formal(formal, m);
}

std::string get_text(term_t t) {
  require_bound(t);
  char* s = nullptr;
  size_t len = 0;
  if (!PL_get_nchars(t, &len, &s, CVT_ATOM | CVT_STRING | REP_UTF8)) throw_type_error("atom", t);
  return std::string(s, len);
}

std::optional<std::string> get_opt_text(term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  return get_text(t);
}

double get_number(term_t t) {
  require_bound(t);
  double v = 0;
  if (!PL_is_number(t) || !PL_get_float(t, &v)) throw_type_error("number", t);
  return v;
}

std::optional<double> get_opt_number(term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  return get_number(t);
}

int64_t get_int64(term_t t) {
  require_bound(t);
  int64_t v = 0;
  if (!PL_is_integer(t) || !PL_get_int64(t, &v)) throw_type_error("integer", t);
  return v;
}

bool get_bool(term_t t) {
  require_bound(t);
  int v = 0;
  if (!PL_get_bool(t, &v)) throw_type_error("boolean", t);
  return v != 0;
}

std::vector<std::string> get_text_list(term_t t) {
  std::vector<std::string> out;
  if (PL_is_atom(t) && !PL_get_nil(t)) {
    out.push_back(get_text(t));
    return out;
  }
  if (PL_is_string(t)) {
    out.push_back(get_text(t));
    return out;
  }
  if (PL_skip_list(t, 0, nullptr) != PL_LIST) throw_type_error("list", t);
  term_t list = PL_copy_term_ref(t);
  term_t head = PL_new_term_ref();
  while (PL_get_list(list, head, list)) out.push_back(get_text(head));
  if (!PL_get_nil(list)) throw_type_error("list", t);
  return out;
}

std::string get_type(term_t t) {
  if (PL_is_functor(t, PL_new_functor(PL_new_atom(":"), 2))) {
    term_t prefix = PL_new_term_ref();
    term_t local = PL_new_term_ref();
    if (!PL_get_arg(1, t, prefix) || !PL_get_arg(2, t, local)) throw_type_error("type_name", t);
    if (!PL_is_atom(prefix)) throw_type_error("atom", prefix);
    return reasoner::local_type_name(get_text(local));
  }
  require_bound(t);
  if (!PL_is_atom(t) && !PL_is_string(t)) throw_type_error("type_name", t);
  return reasoner::local_type_name(get_text(t));
}

std::optional<std::string> get_opt_type(term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  return get_type(t);
}

bool unify_opt_float(term_t t, const std::optional<double>& v) {
  return v ? unify_float(t, *v) : unify_atom(t, "NIL");
}

bool unify_opt_atom(term_t t, const std::optional<std::string>& v) {
  return unify_atom(t, v ? std::string_view(*v) : std::string_view("NIL"));
}

bool unify_float_list(term_t t, std::span<const double> values) {
  term_t list = PL_copy_term_ref(t);
  term_t head = PL_new_term_ref();
  for (double v : values) {
    if (!check(PL_unify_list(list, head, list)) || !unify_float(head, v)) return false;
  }
  return check(PL_unify_nil(list));
}

bool unify_atom_list(term_t t, const std::vector<std::string>& values) {
  term_t list = PL_copy_term_ref(t);
  term_t head = PL_new_term_ref();
  for (const auto& v : values) {
    if (!check(PL_unify_list(list, head, list)) || !unify_atom(head, v)) return false;
  }
  return check(PL_unify_nil(list));
}

}  // namespace placekb::pl

// ---- registration --------------------------------------------------------------------

extern "C" install_t install_placekb4pl() {
  using namespace placekb::pl;
  using R = placekb::reasoner::Role;
  struct Def {
    const char* name;
    size_t arity;
    foreign_t (*f)(term_t, int, control_t);
    int flags;
  };
  constexpr int ND = PL_FA_VARARGS | PL_FA_NONDETERMINISTIC;
  constexpr int D = PL_FA_VARARGS;
  const Def defs[] = {
      {"$placekb_open", 3, pl_open, D},
      {"placekb_close", 0, pl_close0, D},
      {"placekb_close", 1, pl_close1, D},
      {"placekb_current", 1, pl_current, D},
      {"placekb_use", 1, pl_use, D},
      {"$placekb_store_info", 4, pl_store_info, D},
      {"$placekb_statistics", 5, pl_statistics, D},
      {"$placekb_ingest", 8, pl_ingest, D},
      {"ep_inst", 1, pl_ep_inst, ND},
      {"ep_start_end_time", 3, pl_ep_start_end_time, ND},
      {"u_occurs", 4, pl_u_occurs, ND},
      {"u_occurs", 5, pl_u_occurs, ND},
      {"event_type", 2, pl_event_type, ND},
      {"obj_type", 2, pl_obj_type, ND},
      {"acted_on", 2, pl_participant<R::ObjectActedOn, true>, ND},
      {"object_acted_on", 2, pl_participant<R::ObjectActedOn, false>, ND},
      {"performed_by", 2, pl_participant<R::PerformedBy, false>, ND},
      {"in_contact", 3, pl_in_contact, ND},
      {"supported_by", 4, pl_supported_by, ND},
      {"actor_pose", 4, pl_actor_pose, D},
      {"actor_traj", 6, pl_actor_traj, D},
      {"placement", 6, pl_placement, ND},
  };
  for (const auto& d : defs) {
    PL_register_foreign_in_module("placekb", d.name, d.arity, reinterpret_cast<pl_function_t>(d.f),
                                  d.flags);
  }
  if (placekb_install_learn) placekb_install_learn();
  if (placekb_install_costmap) placekb_install_costmap();
}
