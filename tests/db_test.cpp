// db: schema migration, pragmas, statements, transactions, pose chunks.
#include <fmt/format.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "db/poses.h"
#include "db/store.h"
#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::db;

namespace {
int64_t add_entity(const Store& s) {
  s.exec("INSERT INTO episodes(name, source_files, content_hash) VALUES ('e1', '[]', 'h')");
  auto st = s.prepare("INSERT INTO entities(episode_id, name, class) VALUES (?, 'Cup_1', 'Cup')");
  st.bind(1, s.last_insert_rowid()).run();
  return s.last_insert_rowid();
}
}  // namespace

TEST_CASE("a new store is migrated to the current version with WAL and foreign keys") {
  placekb::test::TempDir dir("db_test_migrate");  // removed with its -wal and -shm
  auto path = dir.file("s.db");
  {
    auto s = Store::open(path);
    REQUIRE(s.schema_version() == Store::current_schema_version());
    auto jm = s.prepare("PRAGMA journal_mode");
    REQUIRE(jm.step());
    CHECK(jm.text(0) == "wal");
    auto fk = s.prepare("PRAGMA foreign_keys");
    REQUIRE(fk.step());
    CHECK(fk.int64(0) == 1);
    auto aliases = s.prepare("SELECT count(*) FROM type_aliases WHERE alias = 'spoon'");
    REQUIRE(aliases.step());
    CHECK(aliases.int64(0) == 2);  // SpoonSoup and SpoonDessert, matched case-insensitively
  }
  // Reopening does not re-run migrations (they would fail on existing tables).
  auto s2 = Store::open(path);
  CHECK(s2.schema_version() == Store::current_schema_version());
  auto ro = Store::open(path, {.read_only = true});
  CHECK_THROWS_AS(
      ro.exec("INSERT INTO episodes(name, source_files, content_hash) VALUES ('x','[]','h')"),
      Error);
}

TEST_CASE("a rolled-back transaction leaves nothing behind") {
  auto s = Store::open(":memory:");
  {
    Transaction tx(s);
    s.exec("INSERT INTO episodes(name, source_files, content_hash) VALUES ('e1', '[]', 'h')");
  }
  auto c = s.prepare("SELECT count(*) FROM episodes");
  REQUIRE(c.step());
  CHECK(c.int64(0) == 0);
}

TEST_CASE("bound parameters carry quotes and NULLs verbatim") {
  auto s = Store::open(":memory:");
  auto ins = s.prepare(
      "INSERT INTO episodes(name, source_files, content_hash, start_time) VALUES (?,?,?,?)");
  ins.bind_all(std::string("it's; DROP TABLE episodes"), "[]", "h", std::optional<double>{}).run();
  auto q = s.prepare("SELECT name, start_time FROM episodes");
  REQUIRE(q.step());
  CHECK(q.text(0) == "it's; DROP TABLE episodes");
  CHECK(q.is_null(1));
}

TEST_CASE("deleting an episode cascades to what it owns") {
  auto s = Store::open(":memory:");
  int64_t e = add_entity(s);
  {
    PoseChunkWriter w(s);
    w.add(e, {1.0, 1, 2, 3, 0, 0, 0, 1});
    w.flush();
  }
  s.exec("DELETE FROM episodes");
  auto c = s.prepare("SELECT (SELECT count(*) FROM entities) + (SELECT count(*) FROM pose_chunks)");
  REQUIRE(c.step());
  CHECK(c.int64(0) == 0);
}

TEST_CASE("pose lookup returns the latest sample at or before t, across chunk boundaries") {
  auto s = Store::open(":memory:");
  int64_t e = add_entity(s);
  // 1000 samples at t = 0.5 * i with x = i: more than seven chunks.
  const int n = 1000;
  {
    Transaction tx(s);
    PoseChunkWriter w(s);
    for (int i = 0; i < n; ++i) w.add(e, {0.5 * i, double(i), 0, 0, 0, 0, 0, 1});
    w.flush();
    CHECK(w.samples_written() == n);
    tx.commit();
  }
  auto chunks = s.prepare("SELECT count(*), sum(n) FROM pose_chunks");
  REQUIRE(chunks.step());
  CHECK(chunks.int64(0) == (n + kChunkSamples - 1) / kChunkSamples);
  CHECK(chunks.int64(1) == n);

  PoseReader r(s);
  CHECK_FALSE(r.at(e, -0.1).has_value());         // before the first sample
  CHECK(r.at(e, 0.0)->x == 0);                    // exactly at a sample
  CHECK(r.at(e, 0.74)->x == 1);                   // between samples 1 (0.5) and 2 (1.0)
  for (int i : {127, 128, 129, 255, 256, 999}) {  // around chunk boundaries
    CHECK(r.at(e, 0.5 * i)->x == i);
    CHECK(r.at(e, 0.5 * i + 0.25)->x == i);
  }
  CHECK(r.at(e, 1e9)->x == n - 1);    // after the last: the last
  auto seg = r.range(e, 63.9, 65.1);  // samples 128 (64.0), 129, 130 (65.0)
  REQUIRE(seg.size() == 3);
  CHECK(seg.front().x == 128);
  CHECK(seg.back().x == 130);
}

TEST_CASE("pose writer rejects samples that go back in time") {
  auto s = Store::open(":memory:");
  int64_t e = add_entity(s);
  PoseChunkWriter w(s);
  w.add(e, {2.0, 0, 0, 0, 0, 0, 0, 1});
  w.add(e, {2.0, 5, 0, 0, 0, 0, 0, 1});  // same t: replaces
  CHECK_THROWS_AS(w.add(e, {1.0, 0, 0, 0, 0, 0, 0, 1}), Error);
  w.flush();
  PoseReader r(s);
  CHECK(r.at(e, 2.0)->x == 5);
}

TEST_CASE("a cached statement is prepared once and reset when its lease ends") {
  placekb::test::TempDir dir("db_test_cached");  // removed with its -wal and -shm
  auto path = dir.file("s.db");
  auto s = Store::open(path);
  add_entity(s);
  s.exec("INSERT INTO entities(episode_id, name, class) VALUES (1, 'Cup_2', 'Cup')");
  const char* sql = "SELECT name FROM entities WHERE class = ? ORDER BY name";
  sqlite3_stmt* raw = nullptr;
  {
    auto q = s.cached(sql);
    q->bind(1, "Cup");
    REQUIRE(q->step());
    CHECK(q->text(0) == "Cup_1");
    raw = sqlite3_next_stmt(s.handle(), nullptr);
    // Left half-stepped on purpose: the lease must reset it.
    CHECK(sqlite3_stmt_busy(raw));
  }
  CHECK_FALSE(sqlite3_stmt_busy(raw));
  // A half-stepped statement would hold a read transaction; a reset one holds none, so
  // the connection is back in autocommit with nothing pending.
  CHECK(sqlite3_get_autocommit(s.handle()));
  {
    auto q = s.cached(sql);
    CHECK(sqlite3_next_stmt(s.handle(), nullptr) == raw);  // the same statement again
    q->bind(1, "Cup");
    std::vector<std::string> names;
    while (q->step()) names.push_back(q->text(0));
    CHECK(names == std::vector<std::string>{"Cup_1", "Cup_2"});
  }
  {
    auto q = s.cached(sql);  // bindings were cleared: NULL matches nothing
    CHECK_FALSE(q->step());
  }
}

TEST_CASE("moving a store keeps its cached statements usable") {
  placekb::test::TempDir dir("db_test_cached_move");  // removed with its -wal and -shm
  auto path = dir.file("s.db");
  auto a = Store::open(path);
  { a.cached("SELECT count(*) FROM episodes")->step(); }
  Store b = std::move(a);
  auto q = b.cached("SELECT count(*) FROM episodes");
  REQUIRE(q->step());
  CHECK(q->int64(0) == 0);
}

TEST_CASE("several leases of one SQL at once, each given back to the pool") {
  auto s = Store::open(":memory:");
  const char* sql = "SELECT count(*) FROM episodes";
  {
    auto a = s.cached(sql);
    auto b = s.cached(sql);  // nested use of the same query: a second statement
    REQUIRE(a->step());
    REQUIRE(b->step());
    CHECK(s.pooled_statements() == 0);
  }
  CHECK(s.pooled_statements() == 2);
  { auto c = s.cached(sql); }
  CHECK(s.pooled_statements() == 2);  // taken from the pool and given back
}

TEST_CASE("a nested transaction is a savepoint: it rolls back alone or commits with the outer") {
  auto s = Store::open(":memory:");
  auto count = [&] {
    auto c = s.prepare("SELECT count(*) FROM episodes");
    c.step();
    return c.int64(0);
  };
  {
    Transaction outer(s);
    s.exec("INSERT INTO episodes(name, source_files, content_hash) VALUES ('a', '[]', 'h')");
    {
      Transaction inner(s);
      s.exec("INSERT INTO episodes(name, source_files, content_hash) VALUES ('b', '[]', 'h')");
    }  // rolled back: only b goes
    CHECK(count() == 1);
    {
      Transaction inner(s);
      s.exec("INSERT INTO episodes(name, source_files, content_hash) VALUES ('c', '[]', 'h')");
      inner.commit();
    }
    outer.commit();
  }
  CHECK(count() == 2);
  CHECK(sqlite3_get_autocommit(s.handle()));
}

TEST_CASE("the change stamp moves with this connection's writes and others' commits") {
  placekb::test::TempDir dir("db_test_stamp");  // removed with its -wal and -shm
  auto path = dir.file("s.db");
  auto a = Store::open(path);
  const ChangeStamp s0 = a.change_stamp();
  CHECK(a.change_stamp() == s0);  // nothing happened
  add_entity(a);
  const ChangeStamp s1 = a.change_stamp();
  CHECK(s1 != s0);
  {
    auto b = Store::open(path);
    b.exec("INSERT INTO episodes(name, source_files, content_hash) VALUES ('e2', '[]', 'h')");
  }
  CHECK(a.change_stamp() != s1);
}

TEST_CASE("a pose reader sees chunks that another connection commits") {
  placekb::test::TempDir dir("db_test_reader_other");  // removed with its -wal and -shm
  auto path = dir.file("s.db");
  auto a = Store::open(path);
  const int64_t e = add_entity(a);
  auto write = [&](const Store& s, int from, int to) {
    Transaction tx(s);
    PoseChunkWriter w(s);
    for (int i = from; i < to; ++i) w.add(e, {double(i), double(i), 0, 0, 0, 0, 0, 1});
    w.flush();
    tx.commit();
  };
  write(a, 0, 200);
  PoseReader r(a);
  CHECK(r.at(e, 1e6)->x == 199);
  CHECK(r.at(e, 1e6)->x == 199);  // the cached directory, the blob handle still open
  auto b = Store::open(path);
  write(b, 200, 300);
  CHECK(r.at(e, 1e6)->x == 199);  // the open blob handle keeps the snapshot
  r.release();
  CHECK(r.at(e, 1e6)->x == 299);  // a new snapshot: the directory is reloaded
  write(a, 300, 310);             // this connection's own write, blob handle open
  CHECK(r.at(e, 1e6)->x == 309);
}
