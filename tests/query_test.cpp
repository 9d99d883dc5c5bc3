// reasoner/query on hand-built rows: every expected value below is fixed by the rows
// this file inserts, not by running the code under test.
#include "reasoner/query.h"

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <tuple>

#include "db/poses.h"
#include "tests/test_support.h"

using placekb::Error;
using namespace placekb::reasoner;
namespace db = placekb::db;

namespace {

struct Fixture {
  placekb::test::TempDir dir{"query"};
  db::Store store = db::Store::open(dir.file("q.db"));
  int64_t ep0 = 0, ep1 = 0;
  int64_t bowl = 0, cup = 0, hand = 0, table = 0, sink = 0, other_bowl = 0, spoon = 0;

  int64_t episode(const char* name, std::optional<double> start, std::optional<double> end) {
    store
        .prepare(
            "INSERT INTO episodes(name, start_time, end_time, source_files, content_hash)"
            " VALUES (?,?,?,'[]',?)")
        .bind_all(name, start, end, name)
        .run();
    return store.last_insert_rowid();
  }
  int64_t entity(int64_t ep, const char* name, const char* cls, const char* kind) {
    store
        .prepare(
            "INSERT INTO entities(episode_id, name, class, class_iri, kind) VALUES (?,?,?,?,?)")
        .bind_all(ep, name, cls, std::string("http://knowrob.org/kb/knowrob.owl#") + cls, kind)
        .run();
    return store.last_insert_rowid();
  }
  int64_t event(int64_t ep, const char* name, const char* type, double start,
                std::optional<double> end) {
    store
        .prepare(
            "INSERT INTO events(episode_id, name, type, type_iri, start_time, end_time)"
            " VALUES (?,?,?,?,?,?)")
        .bind_all(ep, name, type, std::string("http://knowrob.org/kb/knowrob.owl#") + type, start,
                  end)
        .run();
    return store.last_insert_rowid();
  }
  void part(int64_t ev, const char* role, int ord, int64_t en) {
    store.prepare("INSERT INTO event_participants(event_pk, role, ord, entity_pk) VALUES (?,?,?,?)")
        .bind_all(ev, role, ord, en)
        .run();
  }

  Fixture() {
    ep0 = episode("u_0", 0.0, 20.0);
    ep1 = episode("u_1", std::nullopt, std::nullopt);  // extent comes from its events
    bowl = entity(ep0, "Bowl_1", "Bowl", "object");
    cup = entity(ep0, "Cup_1", "Cup", "object");
    hand = entity(ep0, "RightHand_1", "RightHand", "hand");
    table = entity(ep0, "Table_1", "IslandArea", "surface");
    sink = entity(ep0, "Sink_1", "Sink", "surface");
    other_bowl = entity(ep1, "Bowl_9", "Bowl", "object");
    spoon = entity(ep1, "Spoon_1", "Spoon", "object");
    // Inserted out of time order, to check the (episode, start) ordering.
    int64_t g2 = event(ep0, "GraspingSomething_b", "GraspingSomething", 5.0, 6.0);
    int64_t g1 = event(ep0, "GraspingSomething_a", "GraspingSomething", 1.0, 3.0);
    int64_t t1 = event(ep0, "TouchingSituation_c", "TouchingSituation", 0.5, 1.0);
    int64_t s1 = event(ep0, "SupportedBySituation_d", "SupportedBySituation", 0.0, 1.5);
    int64_t open = event(ep0, "OpeningDrawer_e", "OpeningDrawer", 7.0, std::nullopt);
    int64_t g3 = event(ep1, "GraspingSomething_a", "GraspingSomething", 2.0, 4.0);
    int64_t g4 = event(ep1, "GraspingSomething_z", "GraspingSomething", 8.0, 9.5);
    part(g1, "objectActedOn", 0, bowl);
    part(g1, "performedBy", 0, hand);
    part(g2, "objectActedOn", 0, cup);
    part(g2, "performedBy", 0, hand);
    part(t1, "inContact", 0, bowl);
    part(t1, "inContact", 1, table);
    part(s1, "isSupported", 0, bowl);
    part(s1, "isSupporting", 0, sink);
    part(open, "performedBy", 0, hand);
    part(g3, "objectActedOn", 0, other_bowl);
    part(g4, "objectActedOn", 0, spoon);
  }
};

template <class C, class F>
auto collect(C& c, F f) {
  std::vector<decltype(f(c))> out;
  while (c.next()) out.push_back(f(c));
  return out;
}

using Ev = std::tuple<std::string, std::string, double>;

}  // namespace

TEST_CASE("local_type_name accepts all three spellings", "[query]") {
  CHECK(local_type_name("GraspingSomething") == "GraspingSomething");
  CHECK(local_type_name("knowrob:GraspingSomething") == "GraspingSomething");
  CHECK(local_type_name("http://knowrob.org/kb/knowrob.owl#GraspingSomething") ==
        "GraspingSomething");
  CHECK(local_type_name("http://example.org/types/Bowl") == "Bowl");
}

TEST_CASE("episodes with their extent", "[query]") {
  Fixture fx;
  Session s(fx.store);
  EpisodeCursor all(s);
  auto rows = collect(all, [](auto& c) {
    return std::tuple(std::string(c.name()), c.start().value_or(-1), c.end().value_or(-1));
  });
  REQUIRE(rows.size() == 2);
  CHECK(rows[0] == std::tuple(std::string("u_0"), 0.0, 20.0));
  // u_1 has no logged extent: its events run from 2.0 to 9.5.
  CHECK(rows[1] == std::tuple(std::string("u_1"), 2.0, 9.5));

  EpisodeCursor one(s, std::string("u_1"));
  REQUIRE(one.next());
  CHECK(one.name() == "u_1");
  // The schema's defaults, as the fixture sets no key.
  CHECK(one.kitchen() == "KITCHEN");
  CHECK(one.human() == "UNKNOWN");
  CHECK(one.context() == "UNKNOWN");
  CHECK(one.table() == "UNKNOWN");
  CHECK_FALSE(one.next());
  EpisodeCursor none(s, std::string("u_7"));
  CHECK_FALSE(none.next());
}

TEST_CASE("events by episode, type and time", "[query]") {
  Fixture fx;
  Session s(fx.store);
  auto ev = [](auto& c) {
    return Ev(std::string(c.episode()), std::string(c.name()), c.start().value_or(-1));
  };

  EventCursor u0(s, EventFilter{.episode = "u_0"});
  CHECK(collect(u0, ev) == std::vector<Ev>{{"u_0", "SupportedBySituation_d", 0.0},
                                           {"u_0", "TouchingSituation_c", 0.5},
                                           {"u_0", "GraspingSomething_a", 1.0},
                                           {"u_0", "GraspingSomething_b", 5.0},
                                           {"u_0", "OpeningDrawer_e", 7.0}});

  for (std::string type : {"GraspingSomething", "knowrob:GraspingSomething",
                           "http://knowrob.org/kb/knowrob.owl#GraspingSomething"}) {
    EventCursor g(s, EventFilter{.type = type});
    CHECK(collect(g, ev) == std::vector<Ev>{{"u_0", "GraspingSomething_a", 1.0},
                                            {"u_0", "GraspingSomething_b", 5.0},
                                            {"u_1", "GraspingSomething_a", 2.0},
                                            {"u_1", "GraspingSomething_z", 8.0}});
  }

  // A name used in two episodes gives one row per episode.
  EventCursor byname(s, EventFilter{.event = "GraspingSomething_a"});
  CHECK(collect(byname, ev) ==
        std::vector<Ev>{{"u_0", "GraspingSomething_a", 1.0}, {"u_1", "GraspingSomething_a", 2.0}});

  // Overlap with [6.5, 7.5]: only the open-ended OpeningDrawer (5..6 ends before).
  EventCursor win(s, EventFilter{.episode = "u_0", .from = 6.5, .to = 7.5});
  CHECK(collect(win, ev) == std::vector<Ev>{{"u_0", "OpeningDrawer_e", 7.0}});

  EventCursor exact(s, EventFilter{.start = 5.0});
  REQUIRE(exact.next());
  CHECK(exact.name() == "GraspingSomething_b");
  CHECK(exact.end() == 6.0);
  CHECK_FALSE(exact.next());

  EventCursor open(s, EventFilter{.event = "OpeningDrawer_e"});
  REQUIRE(open.next());
  CHECK_FALSE(open.end().has_value());
}

TEST_CASE("participants, contacts and supports", "[query]") {
  Fixture fx;
  Session s(fx.store);
  using P = std::pair<std::string, std::string>;

  // acted_on(Ev, knowrob:'Bowl'): the grasps of bowls in both episodes.
  ParticipantCursor bowls(s, {.role = Role::ObjectActedOn, .entity_class = "knowrob:Bowl"});
  auto got = collect(bowls, [](auto& c) { return P(c.episode(), c.entity()); });
  CHECK(std::set<P>(got.begin(), got.end()) == std::set<P>{{"u_0", "Bowl_1"}, {"u_1", "Bowl_9"}});

  ParticipantCursor by(s, {.role = Role::PerformedBy, .entity = "RightHand_1"});
  auto evs = collect(by, [](auto& c) { return std::string(c.event()); });
  CHECK(std::set<std::string>(evs.begin(), evs.end()) ==
        std::set<std::string>{"GraspingSomething_a", "GraspingSomething_b", "OpeningDrawer_e"});

  ParticipantCursor obj(
      s, {.role = Role::ObjectActedOn, .episode = "u_0", .event = "GraspingSomething_b"});
  REQUIRE(obj.next());
  CHECK(obj.entity() == "Cup_1");
  CHECK(obj.entity_class() == "Cup");
  CHECK_FALSE(obj.next());

  ContactCursor contacts(s);
  auto pairs = collect(contacts, [](auto& c) { return P(c.a(), c.b()); });
  CHECK(pairs == std::vector<P>{{"Bowl_1", "Table_1"}, {"Table_1", "Bowl_1"}});
  ContactCursor with_b(s, {.b = "Bowl_1"});
  REQUIRE(with_b.next());
  CHECK(with_b.a() == "Table_1");
  CHECK(with_b.start() == 0.5);
  CHECK_FALSE(with_b.next());

  SupportCursor sup(s, {.object = "Bowl_1"});
  REQUIRE(sup.next());
  CHECK(sup.surface() == "Sink_1");
  CHECK(sup.start() == 0.0);
  CHECK(sup.end() == 1.5);
  CHECK_FALSE(sup.next());
  SupportCursor nosup(s, {.object = "Cup_1"});
  CHECK_FALSE(nosup.next());
}

TEST_CASE("types of entities and events", "[query]") {
  Fixture fx;
  Session s(fx.store);
  TypeCursor bowl(s, {.type = "http://knowrob.org/kb/knowrob.owl#Bowl"});
  auto names = collect(bowl, [](auto& c) { return std::string(c.instance()); });
  CHECK(std::set<std::string>(names.begin(), names.end()) ==
        std::set<std::string>{"Bowl_1", "Bowl_9"});

  TypeCursor ev(s, {.instance = "TouchingSituation_c"});
  REQUIRE(ev.next());
  CHECK(ev.type() == "TouchingSituation");
  CHECK_FALSE(ev.next());

  TypeCursor all(s);
  size_t n = 0;
  while (all.next()) ++n;
  CHECK(n == 7 + 7);  // 7 entities + 7 events

  TypeCursor only_events(s, {.type = "Bowl", .entities = false});
  CHECK_FALSE(only_events.next());
}

TEST_CASE("statements are pooled and reused", "[query]") {
  Fixture fx;
  Session s(fx.store);
  {
    EventCursor a(s, EventFilter{.type = "GraspingSomething"});
    EventCursor b(s, EventFilter{.type = "TouchingSituation"});  // same SQL, second statement
    REQUIRE(a.next());
    REQUIRE(b.next());
    CHECK(b.name() == "TouchingSituation_c");
    CHECK(s.pooled_statements() == 0);
  }
  CHECK(s.pooled_statements() == 2);
  for (int i = 0; i < 1000; ++i) {
    EventCursor c(s, EventFilter{.type = "GraspingSomething"});
    REQUIRE(c.next());  // cut after the first row
  }
  CHECK(s.pooled_statements() == 2);
  int live = 0;
  for (sqlite3_stmt* st = sqlite3_next_stmt(fx.store.handle(), nullptr); st;
       st = sqlite3_next_stmt(fx.store.handle(), st)) {
    ++live;
  }
  CHECK(live == 2);
}

TEST_CASE("actor_pose: latest sample at or before t; actor_traj resamples", "[query]") {
  Fixture fx;
  {
    db::Transaction tx(fx.store);
    db::PoseChunkWriter w(fx.store);
    // Bowl_1: three samples, x = 10 t.
    for (double t : {1.0, 2.0, 3.0}) w.add(fx.bowl, {t, 10 * t, 0.5, 0.9, 0, 0, 0, 1});
    // Cup_1: 300 samples every 0.25 s from t = 0, crossing chunk boundaries (128).
    for (int i = 0; i < 300; ++i) {
      double t = 0.25 * i;
      w.add(fx.cup, {t, static_cast<double>(i), -static_cast<double>(i), 0, 0, 0, 0.6, 0.8});
    }
    w.flush();
    tx.commit();
  }
  PoseQuery q(fx.store);

  CHECK_FALSE(q.actor_pose("u_0", "Bowl_1", 0.5).has_value());  // before the first sample
  auto at1 = q.actor_pose("u_0", "Bowl_1", 1.0);                // exactly at a sample
  REQUIRE(at1);
  CHECK(at1->x == 10.0);
  auto mid = q.actor_pose("u_0", "Bowl_1", 2.999);  // between: the earlier sample
  REQUIRE(mid);
  CHECK(mid->x == 20.0);
  CHECK(mid->t == 2.0);
  auto late = q.actor_pose("u_0", "Bowl_1", 100.0);  // after the last: the last
  REQUIRE(late);
  CHECK(late->x == 30.0);
  CHECK(late->qw == 1.0);

  // Chunk boundary: sample 127 is the last of chunk 0, 128 the first of chunk 1.
  auto c127 = q.actor_pose("u_0", "Cup_1", 127 * 0.25 + 0.1);
  REQUIRE(c127);
  CHECK(c127->x == 127.0);
  auto c128 = q.actor_pose("u_0", "Cup_1", 128 * 0.25);
  REQUIRE(c128);
  CHECK(c128->x == 128.0);
  CHECK(c128->y == -128.0);
  CHECK(c128->qz == 0.6);

  // Resampling at 0.5 s over [0, 3]: 0 and 0.5 precede the first sample.
  auto traj = q.actor_traj("u_0", "Bowl_1", 0.0, 3.0, 0.5);
  std::vector<std::pair<double, double>> tx;
  for (const auto& s : traj) tx.emplace_back(s.t, s.x);
  CHECK(tx == std::vector<std::pair<double, double>>{
                  {1.0, 10.0}, {1.5, 10.0}, {2.0, 20.0}, {2.5, 20.0}, {3.0, 30.0}});

  // Across chunks: every 10 s from 5 to 65 picks sample 4 t.
  auto cup = q.actor_traj("u_0", "Cup_1", 5.0, 65.0, 10.0);
  REQUIRE(cup.size() == 7);
  for (size_t i = 0; i < cup.size(); ++i) {
    CHECK(cup[i].t == 5.0 + 10.0 * static_cast<double>(i));
    CHECK(cup[i].x == 4 * cup[i].t);
  }
  CHECK(q.actor_traj("u_0", "Cup_1", 5.0, 4.0, 1.0).empty());  // end before start
  CHECK_THROWS_AS(q.actor_traj("u_0", "Cup_1", 0.0, 1.0, 0.0), Error);

  auto unknown_ep = q.lookup("u_9", "Bowl_1");
  CHECK_FALSE(unknown_ep.episode_found);
  auto unknown_actor = q.lookup("u_0", "Bowl_9");  // Bowl_9 belongs to u_1
  CHECK(unknown_actor.episode_found);
  CHECK_FALSE(unknown_actor.pk.has_value());
  try {
    q.actor_pose("u_9", "Bowl_1", 1.0);
    FAIL("no error for an unknown episode");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::NotFound);
  }
  // No pose for an actor without samples.
  CHECK_FALSE(q.actor_pose("u_0", "Table_1", 5.0).has_value());
}

TEST_CASE("the UnrealExperiment individual is not an event of its episode", "[query]") {
  Fixture fx;
  fx.event(fx.ep0, "UnrealExperiment_x", "UnrealExperiment", 0.0, 20.0);
  Session s(fx.store);
  EventCursor c(s, EventFilter{.episode = "u_0"});
  size_t n = 0;
  while (c.next()) {
    CHECK(c.type() != "UnrealExperiment");
    ++n;
  }
  CHECK(n == 5);
  EventCursor with(s, EventFilter{.episode = "u_0", .include_experiment = true});
  n = 0;
  while (with.next()) ++n;
  CHECK(n == 6);
  TypeCursor t(s, {.instance = "UnrealExperiment_x"});  // still an individual with a type
  REQUIRE(t.next());
  CHECK(t.type() == "UnrealExperiment");
}

TEST_CASE("PoseQuery::at agrees with db::PoseReader::at and sees new chunks", "[query]") {
  Fixture fx;
  auto write = [&](int from, int to) {
    db::Transaction tx(fx.store);
    db::PoseChunkWriter w(fx.store);
    for (int i = from; i < to; ++i) {
      double t = 0.5 * i + 0.125 * (i % 3);  // uneven spacing
      w.add(fx.bowl, {t, static_cast<double>(i), 0, 0, 0, 0, 0, 1});
    }
    w.flush();
    tx.commit();
  };
  write(0, 1000);
  PoseQuery q(fx.store);
  db::PoseReader r(fx.store);
  for (int k = -3; k < 1100; ++k) {
    double t = 0.25 * k + 0.01;
    auto a = q.at(fx.bowl, t);
    auto b = r.at(fx.bowl, t);
    REQUIRE(a.has_value() == b.has_value());
    if (a) {
      CHECK(a->t == b->t);
      CHECK(a->x == b->x);
    }
  }
  // A later commit adds chunks; the cached chunk directory must notice.
  CHECK(q.at(fx.bowl, 1e6)->x == 999.0);
  write(1000, 1300);
  CHECK(q.at(fx.bowl, 1e6)->x == 1299.0);
}

// `placekb query` end to end, when the CLI and the foreign library are built.
TEST_CASE("placekb query prints bindings or false", "[query][cli]") {
  namespace fs = std::filesystem;
  const fs::path build =
      std::getenv("PLACEKB_BUILD_DIR") ? std::getenv("PLACEKB_BUILD_DIR") : PLACEKB_BUILD_DIR;
  if (!fs::exists(build / "placekb") || !fs::exists(build / "lib" / "placekb4pl.so")) {
    WARN("SKIPPED: placekb or lib/placekb4pl.so is not built");
    return;
  }
  Fixture fx;
  auto run = [&](const std::string& goal, int& status) {
    std::string cmd = fmt::format("'{}' --db '{}' query \"{}\" 2>&1", (build / "placekb").string(),
                                  fx.store.path(), goal);
    std::string out;
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p);
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    status = pclose(p);
    return out;
  };
  int status = 0;
  CHECK(run("u_occurs(u_0, Ev, S, T), event_type(Ev, knowrob:'GraspingSomething'), "
            "acted_on(Ev, knowrob:'Bowl')",
            status) == "Ev = 'GraspingSomething_a'\nS = 1.0\nT = 3.0\n");
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(run("ep_inst(E)", status) == "E = u_0\n\nE = u_1\n");
  CHECK(run("ep_inst(nope)", status) == "false\n");
  CHECK(WEXITSTATUS(status) == 1);
  CHECK(run("ep_inst(u_1)", status) == "true\n");
  CHECK(WEXITSTATUS(status) == 0);
  // Issue 22 item 12: variables left unbound are omitted, as the SWI-Prolog top level
  // does (it printed `O = _8184`); two that share one are `X = Y`; fresh variables inside
  // a value are _A, _B, ...
  CHECK(run("ep_inst(E), O = O", status) == "E = u_0\n\nE = u_1\n");
  CHECK(run("ep_inst(u_1), length([O], 1)", status) == "true\n");
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(run("X = Y, ep_inst(u_1)", status) == "X = Y\n");
  CHECK(run("length(L, 2), Z = f(W)", status) == "L = [_A,_B]\nZ = f(W)\n");
}
