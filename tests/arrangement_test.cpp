// The arrangement model (learner/arrangement.h, SPEC §8): seat frames, facing, the exact
// overlap test, the footprints table, the seat finder and the robust density. Expected
// values come from hand geometry and from the mixtures the data are drawn from, never
// from the code under test.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "db/store.h"
#include "learner/arrangement.h"
#include "learner/footprint.h"
#include "test_support.h"

namespace lr = placekb::learner;
using Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

lr::Pose pose(double x, double y, double yaw = 0) {
  return {x, y, yaw};
}

// A deterministic standard-normal-like offset: the points of a 7 x 7 grid at
// -3..3 sd / 2 (sd of the grid values: sqrt(mean of k^2/4, k = -3..3) = 1).
std::vector<Vector2d> grid_noise(double sd) {
  std::vector<Vector2d> out;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) out.push_back(Vector2d(i, j) * sd / 2.0);
  return out;
}

lr::ClassTable thesis_classes() {
  return {{"BowlLarge", "dish"}, {"SpoonSoup", "cutlery"}, {"Cup", "drink"}, {"Milk", "shared"}};
}

}  // namespace

TEST_CASE("seat frames: right and forward axes of a facing, both ways") {
  // Facing 0: the person looks along +x, so forward = +x and right = -y.
  const lr::Seat s{1.0, 2.0, 0.0, 1.0, 0};
  Vector2d z = lr::to_seat_frame(s, Vector2d(1.0, 1.9));  // 10 cm towards -y: right
  CHECK(z.x() == Approx(0.1));
  CHECK(z.y() == Approx(0.0).margin(1e-12));
  z = lr::to_seat_frame(s, Vector2d(1.2, 2.0));  // 20 cm along +x: forward
  CHECK(z.x() == Approx(0.0).margin(1e-12));
  CHECK(z.y() == Approx(0.2));
  // Facing pi/2 (looking along +y): right = +x.
  const lr::Seat t{0, 0, kPi / 2, 1.0, 0};
  z = lr::to_seat_frame(t, Vector2d(0.3, 0.4));
  CHECK(z.x() == Approx(0.3));
  CHECK(z.y() == Approx(0.4));
  // Round trip at an odd angle.
  const lr::Seat u{-0.7, 1.3, 2.2, 1.0, 0};
  const Vector2d p(-0.55, 1.41);
  const Vector2d back = lr::from_seat_frame(u, lr::to_seat_frame(u, p));
  CHECK(back.x() == Approx(p.x()));
  CHECK(back.y() == Approx(p.y()));
}

TEST_CASE("facing: into the table across the nearest edge") {
  const placekb::Box box{0.0, 0.0, 1.0, 2.0};  // xmin, ymin, xmax, ymax
  CHECK(lr::facing_from_box(box, Vector2d(0.1, 1.0)) == Approx(0.0).margin(1e-12));
  CHECK(lr::facing_from_box(box, Vector2d(0.9, 1.0)) == Approx(kPi));
  CHECK(lr::facing_from_box(box, Vector2d(0.5, 0.05)) == Approx(kPi / 2));
  CHECK(lr::facing_from_box(box, Vector2d(0.5, 1.95)) == Approx(-kPi / 2));
}

TEST_CASE("overlap: exact for oriented boxes where bounding boxes would say yes") {
  using S = lr::Footprint::Shape;
  const lr::Footprint bar{S::Box, 0.2, 0.04};
  const lr::Footprint square{S::Box, 0.1, 0.1};
  // A square turned 45 degrees centred at (0.15, 0.075): its edge from the left vertex
  // (0.0793, 0.075) to the bottom vertex (0.15, 0.0043) is the line x + y = 0.1543; the
  // bar's corner (0.1, 0.02) has x + y = 0.12, outside. Their axis-aligned bounding
  // boxes do overlap (x 0.079..0.1, y 0.004..0.02).
  CHECK_FALSE(lr::footprints_overlap(bar, pose(0, 0), square, pose(0.15, 0.075, kPi / 4)));
  // Centred at (0.125, 0.05) the square is |x - 0.125| + |y - 0.05| <= 0.0707, and the
  // bar's corner (0.1, 0.02) has 0.025 + 0.03 = 0.055: inside, overlap.
  CHECK(lr::footprints_overlap(bar, pose(0, 0), square, pose(0.125, 0.05, kPi / 4)));
  // A box without a yaw is its circumscribed circle: diameter hypot(0.18, 0.04).
  const lr::Footprint c = lr::without_yaw({S::Box, 0.18, 0.04});
  CHECK(c.shape == S::Circle);
  CHECK(c.length == Approx(std::sqrt(0.18 * 0.18 + 0.04 * 0.04)));
  // Keep-out: a 9 cm cup beside a 16 cm bowl whose centre is 12 cm away overlaps
  // (radii 4.5 + 8 = 12.5 cm), 13 cm away it does not.
  std::vector<lr::Keepout> ko{{"BowlLarge", 0, 0, std::nullopt, {S::Circle, 0.16, 0.16}}};
  CHECK(lr::overlaps_keepout({S::Circle, 0.09, 0.09}, pose(0.12, 0), ko));
  CHECK_FALSE(lr::overlaps_keepout({S::Circle, 0.09, 0.09}, pose(0.13, 0), ko));
}

TEST_CASE("footprints in the store: built-in rows, set, import, fallback") {
  placekb::test::TempDir dir("arr_fp");
  auto store = placekb::db::Store::open(dir.file("s.db"));
  auto t = lr::load_footprints(store);
  REQUIRE(t.count("BowlLarge"));
  CHECK(t.at("BowlLarge").length == Approx(0.16));
  CHECK(t.at("SpoonSoup").shape == lr::Footprint::Shape::Box);
  lr::set_footprint(store, "Tray", {lr::Footprint::Shape::Box, 0.4, 0.3});
  CHECK(lr::footprint_of(lr::load_footprints(store), "Tray").width == Approx(0.3));
  CHECK_THROWS(lr::set_footprint(store, "Tray", {lr::Footprint::Shape::Box, -1, 0.3}));
  {
    std::ofstream f(dir.file("fp.csv"));
    f << "type,shape,length,width\nBowlLarge,circle,0.18,\nPlate,box,0.3,0.2\n";
  }
  CHECK(lr::import_footprints(store, dir.file("fp.csv")) == 2);
  const auto rows = lr::list_footprints(store);
  bool user_bowl = false;
  for (const auto& r : rows)
    if (r.type == "BowlLarge") user_bowl = !r.builtin && r.footprint.length == Approx(0.18);
  CHECK(user_bowl);
  CHECK(lr::footprint_of(lr::load_footprints(store), "Unknown").length == Approx(0.10));
}

namespace {

// Three seats around a 1 x 2 m table: bowls at a known spot, spoons 15 cm to the
// person's right of the bowl and 2 cm forward, cups 10 cm left and 15 cm forward.
struct Layout {
  std::vector<lr::Seat> seats{
      {0.15, 0.6, 0.0, 0, 0}, {0.15, 1.4, 0.0, 0, 0}, {0.85, 1.0, kPi, 0, 0}};
  placekb::Box box{0.0, 0.0, 1.0, 2.0};
  Vector2d spoon{0.15, 0.02}, cup{-0.10, 0.15};
};

std::vector<lr::ArrangementPoint> layout_points(const Layout& L, int per_seat_rounds, bool episodes,
                                                double sd) {
  std::vector<lr::ArrangementPoint> pts;
  const auto noise = grid_noise(sd);
  int ep = 0;
  for (int r = 0; r < per_seat_rounds; ++r) {
    for (size_t s = 0; s < L.seats.size(); ++s) {
      const auto& seat = L.seats[s];
      const Vector2d n = noise[(r * 3 + s * 17) % noise.size()];
      const Vector2d bowl = lr::from_seat_frame(seat, n);
      const Vector2d spoon =
          lr::from_seat_frame(seat, n + L.spoon + noise[(r * 5 + s) % noise.size()] * 0.3);
      const Vector2d cup =
          lr::from_seat_frame(seat, n + L.cup + noise[(r * 11 + s * 3) % noise.size()] * 0.5);
      std::optional<int64_t> e;
      if (episodes) e = ep;
      pts.push_back({"BowlLarge", bowl.x(), bowl.y(), std::nullopt, e, 1.0});
      pts.push_back({"SpoonSoup", spoon.x(), spoon.y(), seat.facing, e, 2.0});
      pts.push_back({"Cup", cup.x(), cup.y(), std::nullopt, e, 3.0});
      if (episodes && s % 2 == 1) ++ep;  // two seats per episode
    }
    if (episodes) ++ep;
  }
  return pts;
}

// The learned seat nearest p (by position).
const lr::Seat& nearest(const lr::Arrangement& a, const Vector2d& p) {
  size_t best = 0;
  for (size_t i = 1; i < a.seats.size(); ++i)
    if ((Vector2d(a.seats[i].x, a.seats[i].y) - p).norm() <
        (Vector2d(a.seats[best].x, a.seats[best].y) - p).norm())
      best = i;
  return a.seats[best];
}

}  // namespace

TEST_CASE("seat finder: pooled placements (no episodes) give the three seats") {
  const Layout L;
  const auto pts = layout_points(L, 12, false, 0.02);
  const auto a = lr::fit_arrangement(pts, thesis_classes(), lr::default_footprints(), L.box);
  REQUIRE(a.seats.size() == 3);
  for (const auto& s : L.seats) {
    const auto& f = nearest(a, Vector2d(s.x, s.y));
    CHECK(std::hypot(f.x - s.x, f.y - s.y) < 0.02);
    CHECK(std::abs(std::remainder(f.facing - s.facing, 2 * kPi)) < 1e-9);
  }
  // The spoon's relative model: its mean is the layout's offset (right, forward).
  const lr::RelModel* spoon = a.model("SpoonSoup");
  REQUIRE(spoon);
  CHECK_FALSE(spoon->table);
  Vector2d mean = Vector2d::Zero();
  for (const auto& c : spoon->components) mean += c.weight * c.mean;
  CHECK(mean.x() == Approx(L.spoon.x()).margin(0.01));
  CHECK(mean.y() == Approx(L.spoon.y()).margin(0.01));
}

TEST_CASE("seat finder: episodes that each set 2 of 3 seats teach all 3") {
  const Layout L;
  const auto pts = layout_points(L, 12, true, 0.02);
  const auto a = lr::fit_arrangement(pts, thesis_classes(), lr::default_footprints(), L.box);
  CHECK(a.seats.size() == 3);
}

TEST_CASE("robust density: pooled over seats, and a floor under identical placements") {
  // One seat, a cup always at exactly the same spot (zero spread): the density is finite
  // and the covariance is the smallest floor, 5 mm: log N(0; 0, 0.005^2 I) =
  // -log(2 pi 0.005^2) = 8.7588 at the spot (one seat: weight 1).
  const placekb::Box box{0.0, 0.0, 1.0, 2.0};
  const lr::Seat s{0.15, 1.0, 0.0, 1, 0};
  std::vector<lr::ArrangementPoint> pts;
  const auto noise = grid_noise(0.02);
  for (size_t i = 0; i < noise.size(); ++i) {
    const Vector2d b = lr::from_seat_frame(s, noise[i]);
    pts.push_back({"BowlLarge", b.x(), b.y(), std::nullopt, std::nullopt, 0});
    const Vector2d c = lr::from_seat_frame(s, Vector2d(-0.1, 0.15));
    pts.push_back({"Cup", c.x(), c.y(), std::nullopt, std::nullopt, 0});
  }
  const auto a = lr::fit_arrangement(pts, thesis_classes(), lr::default_footprints(), box);
  REQUIRE(a.seats.size() == 1);
  const lr::Seat& f = a.seats[0];
  const Vector2d cup = lr::from_seat_frame(f, Vector2d(-0.1, 0.15));
  CHECK(lr::arrangement_log_density(a, "Cup", cup) ==
        Approx(-std::log(2 * kPi * 0.005 * 0.005)).margin(0.05));
  // The bowls are the 7 x 7 grid of sd 2 cm about the seat: the fitted density at the seat
  // is that of N(0, sd^2 I) with the grid's variance (sample variance with 1/n: 0.02^2),
  // -log(2 pi 0.02^2) = 5.9862.
  CHECK(lr::arrangement_log_density(a, "BowlLarge", Vector2d(f.x, f.y)) ==
        Approx(-std::log(2 * kPi * 0.02 * 0.02)).margin(0.1));
  CHECK(std::isinf(lr::arrangement_log_density(a, "Teapot", cup)));
}

TEST_CASE("conditional costmap: the spoon follows the bowl that is there") {
  const Layout L;
  const auto pts = layout_points(L, 12, false, 0.02);
  const auto fp = lr::default_footprints();
  const auto a = lr::fit_arrangement(pts, thesis_classes(), fp, L.box);
  REQUIRE(a.seats.size() == 3);
  const auto& seat = nearest(a, Vector2d(0.15, 0.6));
  // A bowl 3 cm off its learned place: the spoon's costmap is at bowl + R^T offset.
  const Vector2d bowl = lr::from_seat_frame(seat, Vector2d(0.03, -0.02));
  const auto cm =
      lr::arrangement_costmap(a, "SpoonSoup", {{"BowlLarge", bowl.x(), bowl.y(), {}}}, fp);
  CHECK(cm.rule == "started");
  REQUIRE_FALSE(cm.components.empty());
  Vector2d mean = Vector2d::Zero();
  for (const auto& c : cm.components) mean += c.weight * c.mean;
  const Vector2d expect = lr::from_seat_frame(seat, Vector2d(0.03, -0.02) + L.spoon);
  INFO("seat " << seat.x << "," << seat.y << " mean " << mean.transpose() << " expect "
               << expect.transpose() << " comps " << cm.components.size());
  for (size_t i = 0; i < cm.components.size(); ++i)
    UNSCOPED_INFO("comp " << i << " seat " << cm.seat_of[i] << " w " << cm.components[i].weight
                          << " at " << cm.components[i].mean.transpose());
  for (int si = -1; si < 3; ++si)
    if (const auto* om = a.offset("SpoonSoup", "BowlLarge", si))
      for (const auto& c : om->components)
        UNSCOPED_INFO("offset seat " << si << " (" << om->seat << ") " << c.mean.transpose() << " "
                                     << om->choice);
  CHECK((mean - expect).norm() < 0.015);
  // A bowl far off the table is explained by no seat: ignored, and the costmap is the
  // one with nothing placed at the seats.
  const auto far = lr::arrangement_costmap(a, "SpoonSoup", {{"BowlLarge", 100, 100, {}}}, fp);
  REQUIRE(far.ignored.size() == 1);
  CHECK(far.rule == "empty seats");
  CHECK(far.components.size() == lr::arrangement_costmap(a, "SpoonSoup", {}, fp).components.size());
  // Every seat holding a bowl: no seat left for a fourth.
  std::vector<lr::PlacedPose> bowls;
  for (const auto& s : a.seats) bowls.push_back({"BowlLarge", s.x, s.y, {}});
  const auto full = lr::arrangement_costmap(a, "BowlLarge", bowls, fp);
  CHECK(full.components.empty());
  // Keep-out sampling never overlaps a placed object.
  lr::Sampler smp(3);
  const auto cupmap =
      lr::arrangement_costmap(a, "Cup", {{"BowlLarge", bowl.x(), bowl.y(), {}}}, fp);
  for (int i = 0; i < 50; ++i) {
    auto p = lr::sample_avoiding(cupmap.components, cupmap.footprint, cupmap.keepout, smp);
    REQUIRE(p);
    CHECK(std::hypot(p->x - bowl.x(), p->y - bowl.y()) >= (0.16 + 0.09) / 2);
  }
}

TEST_CASE("arrangement in the store: saved and read back") {
  placekb::test::TempDir dir("arr_store");
  auto store = placekb::db::Store::open(dir.file("s.db"));
  const Layout L;
  auto a = lr::fit_arrangement(layout_points(L, 8, false, 0.02), thesis_classes(),
                               lr::default_footprints(), L.box);
  a.key = {"K", "H", "C", "T"};
  lr::save_arrangement(store, a);
  auto b = lr::load_arrangement(store, a.key);
  REQUIRE(b);
  REQUIRE(b->seats.size() == a.seats.size());
  CHECK(b->seats[0].x == a.seats[0].x);
  CHECK(b->models.size() == a.models.size());
  CHECK(b->pooled_offsets.size() == a.pooled_offsets.size());
  const Vector2d p(0.3, 0.7);
  CHECK(lr::arrangement_log_density(*b, "Cup", p) ==
        Approx(lr::arrangement_log_density(a, "Cup", p)));
  CHECK(lr::arrangement_keys(store).size() == 1);
}

TEST_CASE("placement classes and footprints of types no table names, by their words") {
  const lr::ClassTable none;
  CHECK(lr::class_of(none, "Bowl") == "dish");
  CHECK(lr::class_of(none, "knowrob:DinnerPlate") == "dish");
  CHECK(lr::class_of(none, "TeaSpoon") == "cutlery");
  CHECK(lr::class_of(none, "KnifeSteak") == "cutlery");
  CHECK(lr::class_of(none, "Mug") == "drink");
  CHECK(lr::class_of(none, "MilkCarton") == "shared");
  CHECK(lr::class_of(none, "Tray") == "other");
  CHECK(lr::class_of({{"Bowl", "shared"}}, "Bowl") == "shared");  // a table row wins
  const lr::FootprintTable fallback{{"*", {lr::Footprint::Shape::Circle, 0.10, 0.10}}};
  const auto mug = lr::footprint_of(fallback, "Mug");
  CHECK(mug.shape == lr::Footprint::Shape::Circle);
  CHECK(mug.length == 0.09);
  const auto fork = lr::footprint_of(fallback, "ForkDessert");
  CHECK(fork.shape == lr::Footprint::Shape::Box);
  CHECK(fork.length == 0.19);
  CHECK(lr::footprint_of(fallback, "Tray").length == 0.10);  // the table's fallback
}
