// Placement extraction (SPEC §3) on a hand-built episode: every expected storage,
// destination, arm, time and pose below follows from how the episode is constructed,
// and the surface-frame coordinates are worked out by hand in the comments.
#define CATCH_CONFIG_ENABLE_OPTIONAL_STRINGMAKER
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <numbers>

#include "base/geometry.h"
#include "db/poses.h"
#include "db/store.h"
#include "ingest/ingest.h"
#include "reasoner/placements.h"
#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::reasoner;

namespace {

constexpr double kPi = std::numbers::pi;

// The quaternion (x, y, z, w) of a pure rotation about z.
std::array<double, 4> qz(double yaw) {
  return {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)};
}

class Builder {
 public:
  explicit Builder(const db::Store& s, const std::string& name = "hand_built") : s_(s) {
    auto st = s.prepare(
        "INSERT INTO episodes(name, kitchen, human, context, table_name, source_files, "
        "content_hash) VALUES (?1, 'KITCHEN_T', 'ANNA', 'BREAKFAST', 'round_table', '[]', ?1)");
    st.bind(1, name).run();
    ep_ = s.last_insert_rowid();
  }
  int64_t id() const { return ep_; }

  int64_t entity(const std::string& name, const std::string& cls, const std::string& kind,
                 std::optional<std::array<double, 3>> xy_yaw = std::nullopt) {
    auto st = s_.prepare(
        "INSERT INTO entities(episode_id, name, class, kind, x, y, z, qx, qy, qz, qw) "
        "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
    st.bind_all(ep_, name, cls, kind);
    if (xy_yaw) {
      auto q = qz((*xy_yaw)[2]);
      st.bind(5, (*xy_yaw)[0]).bind(6, (*xy_yaw)[1]).bind(7, 0.8);
      for (int i = 0; i < 4; ++i) st.bind(8 + i, q[i]);
    } else {
      for (int i = 5; i <= 11; ++i) st.bind(i, nullptr);
    }
    st.run();
    return pk_[name] = s_.last_insert_rowid();
  }

  // roles: (role, entity name) in log order.
  void event(const std::string& name, const std::string& type, double start, double end,
             std::vector<std::pair<std::string, std::string>> roles) {
    auto st = s_.prepare(
        "INSERT INTO events(episode_id, name, type, start_time, end_time) VALUES (?1,?2,?3,?4,?5)");
    st.bind_all(ep_, name, type, start, end).run();
    int64_t ev = s_.last_insert_rowid();
    auto p = s_.prepare(
        "INSERT INTO event_participants(event_pk, role, ord, entity_pk) VALUES (?1,?2,?3,?4)");
    int ord = 0;
    for (auto& [role, ent] : roles) {
      p.reset();
      p.bind_all(ev, role, ord++, pk_.at(ent)).run();
    }
  }
  void supported(const std::string& name, double a, double b, const std::string& obj,
                 const std::string& surf) {
    event(name, "SupportedBySituation", a, b, {{"isSupported", obj}, {"isSupporting", surf}});
  }
  void touching(const std::string& name, double a, double b, const std::string& x,
                const std::string& y) {
    event(name, "TouchingSituation", a, b, {{"inContact", x}, {"inContact", y}});
  }
  void grasp(const std::string& name, double a, double b, const std::string& obj,
             std::optional<std::string> hand) {
    std::vector<std::pair<std::string, std::string>> r = {{"objectActedOn", obj}};
    if (hand) r.emplace_back("performedBy", *hand);
    event(name, "GraspingSomething", a, b, r);
  }

  // Samples (t, x, y, yaw) for one entity, written in a transaction.
  void poses(const std::string& ent, std::vector<std::array<double, 4>> samples) {
    db::Transaction tx(s_);
    db::PoseChunkWriter w(s_);
    for (auto& [t, x, y, yaw] : samples) {
      auto q = qz(yaw);
      w.add(pk_.at(ent), {t, x, y, 0.9, q[0], q[1], q[2], q[3]});
    }
    w.flush();
    tx.commit();
  }
  void raw_pose(const std::string& ent, double t, double x, double y, std::array<double, 4> q) {
    db::Transaction tx(s_);
    db::PoseChunkWriter w(s_);
    w.add(pk_.at(ent), {t, x, y, 0.9, q[0], q[1], q[2], q[3]});
    w.flush();
    tx.commit();
  }

 private:
  const db::Store& s_;
  int64_t ep_;
  std::map<std::string, int64_t> pk_;
};

const db::Placement& by_object(const std::vector<db::Placement>& rows, const std::string& obj) {
  for (const auto& p : rows)
    if (p.object == obj) return p;
  FAIL("no placement for " << obj);
  throw std::logic_error("unreachable");
}

// The episode every extraction test reads. Surfaces: Table_1 with pose (1, 2, yaw pi/2),
// Drawer_1 without pose, Shelf_1 without an entity pose but with a `surfaces` row
// (-1, 0, yaw pi). Box_1 is an object (a non-surface partner); the hands are hands.
int64_t build_episode(const db::Store& s) {
  s.exec(
      "INSERT INTO surfaces(kitchen, name, x, y, z, qx, qy, qz, qw, sx, sy, sz) VALUES "
      "('KITCHEN_T', 'Shelf_1', -1, 0, 1.2, 0, 0, 1, 0, 0.5, 0.3, 0.02)");
  Builder b(s);
  b.entity("Table_1", "RoundTable", "surface", std::array<double, 3>{1.0, 2.0, kPi / 2});
  b.entity("Drawer_1", "SinkDrawerLeftTop", "surface");
  b.entity("Shelf_1", "FridgeShelf", "surface");
  b.entity("Box_1", "CerealBox", "object");
  b.entity("RightHand_1", "RightHand", "hand");
  b.entity("LeftHand_1", "LeftHand", "hand");
  b.entity("Cup_A", "Cup", "object");
  b.entity("Bowl_B", "BowlLarge", "object");
  b.entity("Spoon_C", "SpoonSoup", "object");
  b.entity("Knife_D", "KnifeTable", "object");
  b.entity("Plate_E", "PlateClassic28", "object");

  // Cup_A: SupportedBy(Drawer_1) beats a later Touching(Shelf_1), a surface; grasped
  // [10, 20] by the right hand; PlacingSomething ends at 19.5, so rest = 19.5 and the
  // sample at 20 (far away) must not be used; at rest supported by Table_1.
  b.supported("Sup_A1", 0, 10, "Cup_A", "Drawer_1");
  b.touching("Touch_A1", 5, 10, "Shelf_1", "Cup_A");
  b.touching("Touch_A2", 10, 20, "RightHand_1", "Cup_A");  // a hand is never a location
  b.grasp("Grasp_A", 10, 20, "Cup_A", "RightHand_1");
  b.event("Place_A", "PlacingSomething", 19.0, 19.5,
          {{"objectActedOn", "Cup_A"}, {"performedBy", "RightHand_1"}});
  b.supported("Sup_A2", 19.5, 100, "Cup_A", "Table_1");
  b.poses("Cup_A", {{0, 0.4, 0.4, 0.1},
                    {10, 0.5, 0.6, 0.3},
                    {15, 1.0, 1.0, 0.5},
                    {19.5, 1.5, 2.2, 1.0},
                    {20, 9.0, 9.0, 2.0}});

  // Bowl_B: touches Box_1 (object, later start) and Shelf_1 (surface): Shelf_1 wins.
  // Grasped [30, 40] by the left hand, no matching PlacingSomething (the one on Bowl_B
  // ends at 45 > 40 + 1 s), so rest = 40; touches Table_1 from 40.5 (0.5 s after rest).
  b.touching("Touch_B1", 0, 30, "Bowl_B", "Shelf_1");
  b.touching("Touch_B2", 1, 30, "Box_1", "Bowl_B");
  b.grasp("Grasp_B", 30, 40, "Bowl_B", "LeftHand_1");
  b.event("Place_B_late", "PlacingSomething", 44.0, 45.0, {{"objectActedOn", "Bowl_B"}});
  b.event("Place_other", "PlacingSomething", 39.0, 39.5, {{"objectActedOn", "Cup_A"}});
  b.touching("Touch_B3", 40.5, 50, "Table_1", "Bowl_B");
  b.poses("Bowl_B", {{29, -0.5, 0.25, -3.0}, {39, 1.25, 1.0, 0.25}, {40.2, 5, 5, 0}});

  // Spoon_C: supported by Drawer_1; grasped [50, 60] by the right hand; the only later
  // contact begins at 61.5 (1.5 s after rest): destination unknown -> incomplete.
  b.supported("Sup_C1", 0, 50, "Spoon_C", "Drawer_1");
  b.touching("Touch_C1", 50, 62, "Spoon_C", "RightHand_1");
  b.grasp("Grasp_C", 50, 60, "Spoon_C", "RightHand_1");
  b.touching("Touch_C2", 61.5, 70, "Spoon_C", "Table_1");
  b.poses("Spoon_C", {{1, 0.1, 0.2, 0.0}, {59, 0.3, 0.4, 0.0}});

  // Knife_D: never supported or touched, no performer; yaw -pi at the grasp.
  b.grasp("Grasp_D", 70, 80, "Knife_D", std::nullopt);
  b.raw_pose("Knife_D", 65, 0.7, 0.8, qz(-kPi));

  // Plate_E: three touching surfaces; at 10 the latest-starting (Table_1 from 2) wins;
  // at rest 20 Table_1 has ended and Drawer_1 and Shelf_1 tie, so the name decides.
  // No pose samples at all: incomplete despite known locations.
  b.touching("Touch_E1", 0, 100, "Plate_E", "Shelf_1");
  b.touching("Touch_E2", 0, 100, "Plate_E", "Drawer_1");
  b.touching("Touch_E3", 2, 15, "Plate_E", "Table_1");
  b.grasp("Grasp_E", 10, 20, "Plate_E", "RightHand_1");
  return b.id();
}

}  // namespace

TEST_CASE("yaw from a quaternion lies in (-pi, pi], with -pi mapped to +pi") {
  auto yaw = [](double a) {
    auto q = qz(a);
    return yaw_from_quaternion(q[0], q[1], q[2], q[3]);
  };
  CHECK(yaw(0.0) == Approx(0.0).margin(1e-15));
  CHECK(yaw(1.0) == Approx(1.0).epsilon(1e-14));
  CHECK(yaw(-2.5) == Approx(-2.5).epsilon(1e-14));
  // Just below +pi stays positive, just above -pi stays negative.
  CHECK(yaw(kPi - 1e-9) == Approx(kPi - 1e-9).epsilon(1e-15));
  CHECK(yaw(kPi - 1e-9) > 0);
  CHECK(yaw(-(kPi - 1e-9)) < 0);
  CHECK(yaw(-(kPi - 1e-9)) == Approx(-(kPi - 1e-9)).epsilon(1e-15));
  // Exactly pi (q = (0,0,1,0)) and -pi (q = (0,0,-1,cos(-pi/2))) both give +pi.
  CHECK(yaw_from_quaternion(0, 0, 1, 0) == kPi);
  CHECK(yaw_from_quaternion(0, 0, -1, 0) == kPi);
  CHECK(yaw(-kPi) > 0);
  CHECK(yaw(-kPi) == Approx(kPi).epsilon(1e-15));
  // A non-normalised quaternion has the same yaw.
  auto q = qz(0.7);
  CHECK(yaw_from_quaternion(3 * q[0], 3 * q[1], 3 * q[2], 3 * q[3]) == Approx(0.7).epsilon(1e-14));
  // Roll and pitch do not leak into yaw: 90 deg about x, then yaw 0.4 about z is
  // q = qz(0.4) * qx(pi/2).
  double c = std::cos(0.2), s = std::sin(0.2), cx = std::cos(kPi / 4), sx = std::sin(kPi / 4);
  CHECK(yaw_from_quaternion(c * sx, s * sx, s * cx, c * cx) == Approx(0.4).epsilon(1e-12));

  CHECK(wrap_angle(-kPi) == kPi);
  CHECK(wrap_angle(kPi) == kPi);
  CHECK(wrap_angle(3 * kPi) == Approx(kPi));
  CHECK(wrap_angle(3 * kPi) > 0);
  CHECK(wrap_angle(-3 * kPi) > 0);
  CHECK(wrap_angle(2 * kPi + 0.5) == Approx(0.5));
  CHECK(wrap_angle(-2 * kPi - 0.5) == Approx(-0.5));
}

TEST_CASE("surface frames: translate, then rotate by minus the surface yaw") {
  // Surface at (1, 2) with yaw pi/2; point (1.5, 2.2): d = (0.5, 0.2); rotating by
  // -pi/2 sends (dx, dy) to (dy, -dx) = (0.2, -0.5); yaw 1.0 becomes 1.0 - pi/2.
  Pose2D s{1.0, 2.0, kPi / 2};
  auto r = to_surface_frame({1.5, 2.2, 1.0}, s);
  CHECK(r.x == Approx(0.2));
  CHECK(r.y == Approx(-0.5));
  CHECK(r.yaw == Approx(1.0 - kPi / 2));
  auto back = from_surface_frame(r, s);
  CHECK(back.x == Approx(1.5));
  CHECK(back.y == Approx(2.2));
  CHECK(back.yaw == Approx(1.0));
  // Relative yaw wraps: -3.0 relative to a surface at yaw pi is pi - 3.0, not -3.0 - pi.
  CHECK(to_surface_frame({0, 0, -3.0}, {0, 0, kPi}).yaw == Approx(kPi - 3.0));
}

TEST_CASE("extraction on a hand-built episode") {
  auto s = db::Store::open(":memory:");
  int64_t ep = build_episode(s);
  REQUIRE(extract_placements(s, ep) == 5);
  auto rows = list_placements(s);
  REQUIRE(rows.size() == 5);
  for (const auto& p : rows) {
    CHECK(p.episode == "hand_built");
    CHECK(p.episode_id == ep);
    CHECK(p.kitchen == "KITCHEN_T");
    CHECK(p.human == "ANNA");
    CHECK(p.context == "BREAKFAST");
    CHECK(p.table == "round_table");
  }

  SECTION("SupportedBy beats Touching; rest is the PlacingSomething's end; surface frame") {
    const auto& p = by_object(rows, "Cup_A");
    CHECK(p.type == "Cup");
    CHECK(p.grasp_event == "Grasp_A");
    CHECK(p.arm == "RIGHT");
    CHECK(p.from_location == "Drawer_1");
    CHECK(p.from_time == 10.0);
    REQUIRE(p.from);
    CHECK(p.from->x == 0.5);  // the sample at exactly t = 10 counts
    CHECK(p.from->y == 0.6);
    CHECK(p.from->yaw == Approx(0.3));
    CHECK_FALSE(p.from_surface);  // Drawer_1 has no pose anywhere
    CHECK(p.to_location == "Table_1");
    CHECK(p.to_time == 19.5);
    REQUIRE(p.to);
    CHECK(p.to->x == 1.5);
    CHECK(p.to->y == 2.2);
    CHECK(p.to->yaw == Approx(1.0));
    REQUIRE(p.to_surface);  // Table_1 at (1, 2, pi/2): see the surface-frame test
    CHECK(p.to_surface->x == Approx(0.2));
    CHECK(p.to_surface->y == Approx(-0.5));
    CHECK(p.to_surface->yaw == Approx(1.0 - kPi / 2));
    CHECK(p.complete);
  }
  SECTION("left hand, surface partner first, no PlacingSomething, a contact 0.5 s after rest") {
    const auto& p = by_object(rows, "Bowl_B");
    CHECK(p.arm == "LEFT");
    CHECK(p.from_location == "Shelf_1");
    REQUIRE(p.from);
    CHECK(p.from->x == -0.5);
    CHECK(p.from->y == 0.25);
    CHECK(p.from->yaw == Approx(-3.0));
    // Shelf_1's pose from the surfaces table: (-1, 0, yaw pi). d = (0.5, 0.25), rotated
    // by -pi: (-0.5, -0.25); yaw -3.0 - pi wraps to pi - 3.0.
    REQUIRE(p.from_surface);
    CHECK(p.from_surface->x == Approx(-0.5));
    CHECK(p.from_surface->y == Approx(-0.25));
    CHECK(p.from_surface->yaw == Approx(kPi - 3.0));
    CHECK(p.to_time == 40.0);
    CHECK(p.to_location == "Table_1");
    REQUIRE(p.to);
    CHECK(p.to->x == 1.25);  // the sample at 39, not the one at 40.2
    CHECK(p.to->y == 1.0);
    // Table_1 at (1, 2, pi/2): d = (0.25, -1.0) -> (dy, -dx) = (-1.0, -0.25).
    REQUIRE(p.to_surface);
    CHECK(p.to_surface->x == Approx(-1.0));
    CHECK(p.to_surface->y == Approx(-0.25));
    CHECK(p.to_surface->yaw == Approx(0.25 - kPi / 2));
    CHECK(p.complete);
  }
  SECTION("a contact 1.5 s after rest does not count, nor does a hand") {
    const auto& p = by_object(rows, "Spoon_C");
    CHECK(p.arm == "RIGHT");
    CHECK(p.from_location == "Drawer_1");
    CHECK(p.to_time == 60.0);
    CHECK_FALSE(p.to_location);
    REQUIRE(p.to);  // the pose is known, the surface is not
    CHECK(p.to->x == 0.3);
    CHECK_FALSE(p.to_surface);
    CHECK_FALSE(p.complete);
  }
  SECTION("an object never supported; no performer; yaw -pi stored as +pi") {
    const auto& p = by_object(rows, "Knife_D");
    CHECK(p.arm == "");
    CHECK_FALSE(p.from_location);
    CHECK_FALSE(p.to_location);
    REQUIRE(p.from);
    CHECK(p.from->yaw > 0);
    CHECK(p.from->yaw == Approx(kPi).epsilon(1e-15));
    CHECK_FALSE(p.complete);
  }
  SECTION("among equal contacts the latest start wins, then the name; no poses -> incomplete") {
    const auto& p = by_object(rows, "Plate_E");
    CHECK(p.from_location == "Table_1");
    CHECK(p.to_location == "Drawer_1");
    CHECK_FALSE(p.from);
    CHECK_FALSE(p.to);
    CHECK_FALSE(p.complete);
  }
  SECTION("filters") {
    CHECK(list_placements(s, {.type = "bowl"}).size() == 1);   // alias -> BowlLarge
    CHECK(list_placements(s, {.type = "SPOON"}).size() == 1);  // -> SpoonSoup|SpoonDessert
    CHECK(list_placements(s, {.type = "Unknown"}).empty());
    CHECK(list_placements(s, {.episode = "hand_built"}).size() == 5);
    CHECK(list_placements(s, {.episode = "other"}).empty());
    CHECK(list_placements(s, {.complete_only = true}).size() == 2);
    CHECK(list_placements(s, {.kitchen = "KITCHEN_T", .table = "round_table"}).size() == 5);
  }
}

TEST_CASE("extraction replaces an episode's rows; refresh only touches new episodes") {
  auto s = db::Store::open(":memory:");
  int64_t ep = build_episode(s);
  CHECK(refresh_placements(s) == 1);
  CHECK(list_placements(s).size() == 5);
  CHECK(refresh_placements(s) == 0);  // nothing new
  CHECK(extract_placements(s, ep) == 5);
  CHECK(list_placements(s).size() == 5);  // replaced, not doubled

  Builder b2(s, "second");
  b2.entity("Cup_Z", "Cup", "object");
  b2.entity("RightHandGlove_9", "RightHandGlove", "hand");
  b2.grasp("Grasp_Z", 1, 2, "Cup_Z", "RightHandGlove_9");
  CHECK(refresh_placements(s) == 1);
  auto z = list_placements(s, {.episode = "second"});
  REQUIRE(z.size() == 1);
  CHECK(z[0].arm == "RIGHT");
  CHECK(list_placements(s).size() == 6);

  CHECK_THROWS_MATCHES(
      extract_placements(s, 12345), Error,
      Catch::Predicate<Error>([](const Error& e) { return e.kind() == Error::Kind::NotFound; }));
}

TEST_CASE("extraction inside a caller's transaction nests as a savepoint") {
  auto s = db::Store::open(":memory:");
  int64_t ep = build_episode(s);
  {
    db::Transaction tx(s);
    CHECK(extract_placements(s, ep) == 5);
    // not committed: rolled back with the caller's transaction
  }
  CHECK(list_placements(s).empty());
  {
    db::Transaction tx(s);
    CHECK(extract_placements(s, ep) == 5);
    tx.commit();
  }
  CHECK(list_placements(s).size() == 5);
}

TEST_CASE("extraction on the real RobCoG OWL logs: contacts only, no poses") {
  std::vector<std::string> files;
  for (const char* f :
       {"robcog/u_0_EventData.owl", "robcog/u_1_EventData.owl", "robcog/u_2_EventData.owl"}) {
    auto p = test::shared_file(f);
    if (!p) return;
    files.push_back(p->string());
  }
  auto s = db::Store::open(":memory:");
  ingest::ingest_paths(s, files, {});
  refresh_placements(s);
  // Expected (episode, grasp, object, type, start, end, storage, destination), read from
  // the OWL files with Python's ElementTree: the touching partner whose interval holds
  // the grasp's start, resp. meets [end, end + 1 s], latest start first. Four grasps
  // begin 0.01-0.1 s after the object's last contact ended, so their storage is unknown.
  struct Want {
    const char *ep, *grasp, *obj, *type;
    double start, end;
    const char *from, *to;
  };
  const std::vector<Want> want = {
      {"u_0", "GraspingSomething_aK7Z", "Spoon_417eUt", "Spoon", 19.470436, 55.527302,
       "Sink_10pWA5", "Island_4e7Es"},
      {"u_0", "GraspingSomething_n58J", "Bowl_10xN6", "Bowl", 40.054924, 53.80619, nullptr,
       "Island_4e7Es"},
      {"u_0", "GraspingSomething_eFbW", "Bowl_2eQnf", "Bowl", 57.398563, 72.816124, nullptr,
       "Sink_10pWA5"},
      {"u_0", "GraspingSomething_1nqV", "MondaminBottle_32sydn", "Bottle", 62.336189, 72.763374,
       "Island_4e7Es", "Sink_10pWA5"},
      {"u_1", "GraspingSomething_itfB", "Bowl_2YtSt", "Bowl", 7.099284, 20.299393, nullptr,
       "Sink_10GIoL"},
      {"u_1", "GraspingSomething_Zzyy", "Cup_3blJ", "Cup", 9.992813, 22.116514, "Island_4zzNk",
       "Sink_10GIoL"},
      {"u_1", "GraspingSomething_4oc1", "Bowl_1Zffr", "Bowl", 24.432219, 31.880051, "Sink_10GIoL",
       "Island_4zzNk"},
      {"u_2", "GraspingSomething_3O7S", "Bowl_19vXb", "Bowl", 10.316236, 17.447952, "Sink_10sjAy",
       "Island_4LNW0"},
      {"u_2", "GraspingSomething_ydvC", "Bowl_2iH1D", "Bowl", 23.959948, 31.795893, nullptr,
       "Sink_10sjAy"},
  };
  auto rows = list_placements(s);
  REQUIRE(rows.size() == want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    const auto& w = want[i];
    const auto& p = rows[i];  // ordered by episode, then grasp start
    INFO(w.grasp);
    CHECK(p.episode == w.ep);
    CHECK(p.grasp_event == w.grasp);
    CHECK(p.object == w.obj);
    CHECK(p.type == w.type);
    CHECK(p.from_time == Approx(w.start));
    CHECK(p.to_time == Approx(w.end));  // no PlacingSomething: rest = G.end
    CHECK(p.from_location == (w.from ? std::optional<std::string>(w.from) : std::nullopt));
    CHECK(p.to_location == std::optional<std::string>(w.to));
    CHECK(p.arm == "");  // the 2016 logs name no performer
    CHECK_FALSE(p.from);
    CHECK_FALSE(p.to);
    CHECK_FALSE(p.complete);
  }
}
