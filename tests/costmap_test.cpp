// learner/costmap: the SPEC §5 query on hand-built models (every expected set is worked
// out by hand from the construction below), and the thesis chapter-5 scenarios on the
// real CSV (expected sets recomputed here from the learned means).
// One file of some 550 lines because it is the specification of one query: each case is
// a scenario of SPEC §5, and splitting them by step would hide which rule a case pins.
#include "learner/costmap.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "tests/test_support.h"

#include "db/surfaces.h"
#include "learner/learn.h"
#include "reasoner/csv.h"

using namespace placekb;
using namespace placekb::learner;

namespace {

const Key kKey{"KITCHEN", "THOMAS", "TABLE-SETTING", "rectangular_table"};

Component comp(int index, double w, double x, double y, double var = 0.0004, int n = 10) {
  Component c;
  c.index = index;
  c.weight = w;
  c.mean = {x, y};
  c.cov << var, 0, 0, var;
  c.yaw_mu = 0.1 * index;
  c.yaw_kappa = 5;
  c.n = n;
  return c;
}

void put_model(const db::Store& s, const Key& key, const std::string& type,
               std::vector<Component> comps, Role role = Role::Destination,
               std::optional<std::string> location = "IslandArea") {
  Model m;
  m.key = key;
  m.type = type;
  m.role = role;
  m.criterion = "fixed";
  m.fingerprint = "test";
  m.symbolic_location = location;
  m.n = 0;
  for (const auto& c : comps) m.n += c.n;
  m.components = std::move(comps);
  save_model(s, m);
}

// SPEC §4 relations, recomputed here: each component of A to the nearest mean of B.
std::vector<Relation> nearest_relations(const std::vector<Model>& models, const Key& key) {
  std::vector<Relation> out;
  for (const auto& a : models) {
    if (a.key != key || a.role != Role::Destination) continue;
    for (const auto& b : models) {
      if (b.key != key || b.role != Role::Destination || b.type == a.type) continue;
      for (const auto& ca : a.components) {
        int best = -1;
        double bd = 1e300;
        for (const auto& cb : b.components) {
          const double d = (ca.mean - cb.mean).norm();
          if (d < bd) {
            bd = d;
            best = cb.index;
          }
        }
        out.push_back({key, a.type, ca.index, b.type, best, bd});
      }
    }
  }
  return out;
}

// The hand-built scene (destination, map frame):
//   SpoonSoup  0 (-0.70, 1.00) w .5   1 (-0.70, 2.00) w .3   2 (-1.10, 1.50) w .2
//   BowlLarge  0 (-0.80, 1.00)        1 (-0.80, 2.00)        2 (-1.00, 1.50)
//   Cup        0 (-0.70, 2.40)        1 (-0.70, 0.50)
// Nearest means: Bowl i -> Spoon i (0.1 each); Cup 0 -> Spoon 1 (0.4), Cup 1 -> Spoon 0
// (0.5). Mean distance to SpoonSoup: Bowl 0.1 < Cup 0.45, so Bowl anchors first.
// SpoonDessert (fewer placements) shares the SPOON alias with SpoonSoup.
db::Store scene() {
  auto s = db::Store::open(":memory:");
  put_model(s, kKey, "SpoonSoup",
            {comp(0, 0.5, -0.7, 1.0), comp(1, 0.3, -0.7, 2.0), comp(2, 0.2, -1.1, 1.5)});
  put_model(s, kKey, "BowlLarge",
            {comp(0, 0.4, -0.8, 1.0), comp(1, 0.4, -0.8, 2.0), comp(2, 0.2, -1.0, 1.5)});
  put_model(s, kKey, "Cup", {comp(0, 0.5, -0.7, 2.4), comp(1, 0.5, -0.7, 0.5)});
  put_model(s, kKey, "SpoonDessert", {comp(0, 1.0, -0.9, 2.9, 0.0004, 3)});
  replace_relations(s, kKey, nearest_relations(load_models(s), kKey));
  return s;
}

std::vector<int> indices(const Costmap& cm) {
  std::vector<int> out;
  for (const auto& c : cm.components) out.push_back(c.index);
  return out;
}

Costmap ask(const db::Store& s, const std::string& type, std::vector<PlacedObject> placed,
            Weights w = Weights::Learned, Role role = Role::Destination) {
  return query_costmap(s, {type, kKey, role, std::move(placed), w});
}

}  // namespace

TEST_CASE("hand-built: the relations the scene stores are the ones the comment claims") {
  auto s = scene();
  auto r = load_relations(s, kKey, "BowlLarge", "SpoonSoup");
  REQUIRE(r.size() == 3);
  for (int i = 0; i < 3; ++i) CHECK(r[i].comp_b == i);
  auto c = load_relations(s, kKey, "Cup", "SpoonSoup");
  REQUIRE(c.size() == 2);
  CHECK(c[0].comp_b == 1);
  CHECK(c[1].comp_b == 0);
  CHECK(c[0].distance == Approx(0.4));
}

TEST_CASE("hand-built a: nothing placed gives every component with the learned weights") {
  auto s = scene();
  auto cm = ask(s, "SpoonSoup", {});
  CHECK(indices(cm) == std::vector<int>{0, 1, 2});
  CHECK(cm.rule == CostmapRule::Cut);
  CHECK(cm.components[0].weight == Approx(0.5));
  CHECK(cm.components[1].weight == Approx(0.3));
  CHECK(cm.components[2].weight == Approx(0.2));
  CHECK(cm.components[1].mean.y() == 2.0);
  CHECK(*cm.surface == "IslandArea");
}

TEST_CASE("hand-built b: a spoon at component 1's mean leaves 0 and 2, renormalised") {
  auto s = scene();
  auto cm = ask(s, "SpoonSoup", {{"SpoonSoup", -0.7, 2.0}});
  CHECK(indices(cm) == std::vector<int>{0, 2});
  CHECK(cm.components[0].weight == Approx(0.5 / 0.7));
  CHECK(cm.components[1].weight == Approx(0.2 / 0.7));
  auto u = ask(s, "SpoonSoup", {{"SpoonSoup", -0.7, 2.0}}, Weights::Uniform);
  CHECK(u.components[0].weight == 0.5);
  CHECK(u.components[1].weight == 0.5);
}

TEST_CASE("hand-built c: a bowl at component i gives exactly spoon i") {
  auto s = scene();
  const double bx[] = {-0.8, -0.8, -1.0}, by[] = {1.0, 2.0, 1.5};
  for (int i = 0; i < 3; ++i) {
    auto cm = ask(s, "SpoonSoup", {{"BowlLarge", bx[i], by[i]}});
    CHECK(indices(cm) == std::vector<int>{i});
    CHECK(cm.rule == CostmapRule::Relation);
    CHECK(cm.anchor == "BowlLarge");
    CHECK(cm.components[0].weight == 1.0);
  }
}

TEST_CASE("hand-built d: the bowl plus its related spoon falls back to the cut costmap") {
  auto s = scene();
  auto cm = ask(s, "SpoonSoup", {{"BowlLarge", -0.8, 2.0}, {"SpoonSoup", -0.7, 2.0}});
  CHECK(indices(cm) == std::vector<int>{0, 2});
  CHECK(cm.rule == CostmapRule::Cut);
}

TEST_CASE("hand-built e: two bowls give their two related spoons") {
  auto s = scene();
  auto cm = ask(s, "SpoonSoup", {{"BowlLarge", -0.8, 1.0}, {"BowlLarge", -1.0, 1.5}});
  CHECK(indices(cm) == std::vector<int>{0, 2});
  CHECK(cm.components[0].weight == Approx(0.5 / 0.7));
  // One of the two related spoons already lies: only the other is free.
  auto cm2 = ask(s, "SpoonSoup",
                 {{"BowlLarge", -0.8, 1.0}, {"BowlLarge", -1.0, 1.5}, {"SpoonSoup", -1.1, 1.5}});
  CHECK(indices(cm2) == std::vector<int>{0});
}

TEST_CASE("hand-built: the nearest anchor type wins, the next one steps in when it is used up") {
  auto s = scene();
  // Cup 0 -> spoon 1, Bowl 0 -> spoon 0. The bowl is nearer (0.1 < 0.45).
  auto cm = ask(s, "SpoonSoup", {{"Cup", -0.7, 2.4}, {"BowlLarge", -0.8, 1.0}});
  CHECK(indices(cm) == std::vector<int>{0});
  CHECK(cm.anchor == "BowlLarge");
  // Spoon 0 lies already: the bowl yields nothing, the cup yields spoon 1.
  auto cm2 =
      ask(s, "SpoonSoup", {{"Cup", -0.7, 2.4}, {"BowlLarge", -0.8, 1.0}, {"SpoonSoup", -0.7, 1.0}});
  CHECK(indices(cm2) == std::vector<int>{1});
  CHECK(cm2.anchor == "Cup");
  // Both anchors used up: the cut costmap (spoons 0 and 1 lie, 2 is left).
  auto cm3 = ask(s, "SpoonSoup",
                 {{"Cup", -0.7, 2.4},
                  {"BowlLarge", -0.8, 1.0},
                  {"SpoonSoup", -0.7, 1.0},
                  {"SpoonSoup", -0.7, 2.0}});
  CHECK(indices(cm3) == std::vector<int>{2});
  CHECK(cm3.rule == CostmapRule::Cut);
}

TEST_CASE("hand-built f: every permutation of the placed list gives the identical result") {
  auto s = scene();
  std::vector<PlacedObject> placed{{"Cup", -0.7, 2.4},
                                   {"BowlLarge", -0.8, 1.0},
                                   {"SpoonSoup", -0.7, 1.0},
                                   {"BowlLarge", -0.8, 2.0}};
  // Expected by hand: bowls cover 0 and 1 -> spoons 0 and 1; spoon 0 is covered -> {1}.
  std::sort(placed.begin(), placed.end(), [](const auto& a, const auto& b) {
    return std::tie(a.type, a.y) < std::tie(b.type, b.y);
  });
  int perms = 0;
  do {
    auto cm = ask(s, "SpoonSoup", placed);
    CHECK(indices(cm) == std::vector<int>{1});
    CHECK(cm.anchor == "BowlLarge");
    CHECK(cm.components[0].weight == 1.0);
    ++perms;
  } while (std::next_permutation(placed.begin(), placed.end(), [](const auto& a, const auto& b) {
    return std::tie(a.type, a.y) < std::tie(b.type, b.y);
  }));
  CHECK(perms == 24);
}

TEST_CASE("hand-built g: every spoon placed gives the empty costmap, not an error") {
  auto s = scene();
  auto cm = ask(s, "SpoonSoup",
                {{"SpoonSoup", -0.7, 1.0}, {"SpoonSoup", -0.7, 2.0}, {"SpoonSoup", -1.1, 1.5}});
  CHECK(cm.components.empty());
  CHECK(cm.rule == CostmapRule::Empty);
  // With an anchor whose related spoon lies, too.
  auto cm2 = ask(s, "SpoonSoup",
                 {{"BowlLarge", -0.8, 1.0},
                  {"SpoonSoup", -0.7, 1.0},
                  {"SpoonSoup", -0.7, 2.0},
                  {"SpoonSoup", -1.1, 1.5}});
  CHECK(cm2.components.empty());
}

TEST_CASE("a placed object covers the component with the highest posterior, weights included") {
  auto s = db::Store::open(":memory:");
  // Equal covariances, (-0.5, 1.5) is equidistant from components 0 and 1 (0.5385) and
  // farther from 2 (0.6): the weight (.5 > .3) makes 0 the cover.
  put_model(s, kKey, "SpoonSoup",
            {comp(0, 0.5, -0.7, 1.0, 0.01), comp(1, 0.3, -0.7, 2.0, 0.01),
             comp(2, 0.2, -1.1, 1.5, 0.01)});
  auto cm = ask(s, "SpoonSoup", {{"SpoonSoup", -0.5, 1.5}});
  CHECK(indices(cm) == std::vector<int>{1, 2});
  REQUIRE(cm.placed.size() == 1);
  CHECK(cm.placed[0].covers == 0);
  // A little closer to 1 than to 0: log posteriors ln.5 - .3104/.02 = -16.21,
  // ln.3 - .2704/.02 = -14.72 and ln.2 - .3604/.02 = -19.63, so 1 covers.
  auto cm2 = ask(s, "SpoonSoup", {{"SpoonSoup", -0.5, 1.52}});
  CHECK(cm2.placed[0].covers == 1);
}

TEST_CASE(
    "type names: aliases resolve, unknown types are NotFound, unmodelled placed ones ignored") {
  auto s = scene();
  // SPOON -> SpoonDessert|SpoonSoup: SpoonSoup has more placements (30 > 3).
  auto cm = ask(s, "spoon", {{"bowl", -0.8, 2.0}});
  CHECK(cm.type == "SpoonSoup");
  CHECK(indices(cm) == std::vector<int>{1});
  CHECK(cm.anchor == "BowlLarge");
  // A placed alias that includes the queried type counts as that type.
  auto cm2 = ask(s, "SpoonSoup", {{"SPOON", -0.7, 2.0}});
  CHECK(indices(cm2) == std::vector<int>{0, 2});
  try {
    ask(s, "Teapot", {});
    FAIL("expected NotFound");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::NotFound);
    CHECK(std::string(e.what()).find("Teapot") != std::string::npos);
  }
  // KnifeTable is a known alias target without a model.
  CHECK_THROWS_AS(ask(s, "knife", {}), Error);
  auto cm3 = ask(s, "SpoonSoup", {{"Teapot", -0.7, 1.0}, {"knife", 0, 0}});
  CHECK(indices(cm3) == std::vector<int>{0, 1, 2});
  CHECK(cm3.ignored == std::vector<std::string>{"Teapot", "knife"});
}

TEST_CASE("storage role: the storage model, always a cut costmap") {
  auto s = scene();
  put_model(s, kKey, "SpoonSoup", {comp(0, 1.0, 1.0, 0.8)}, Role::Storage, "SinkDrawerLeftTop");
  auto cm = ask(s, "SpoonSoup", {{"BowlLarge", -0.8, 1.0}}, Weights::Learned, Role::Storage);
  CHECK(indices(cm) == std::vector<int>{0});
  CHECK(cm.components[0].mean.x() == 1.0);
  CHECK(*cm.surface == "SinkDrawerLeftTop");
  CostmapEngine e(s);
  CHECK(e.symbolic_location("spoon", kKey, Role::Storage) == "SinkDrawerLeftTop");
  CHECK(e.symbolic_location("spoon", kKey, Role::Destination) == "IslandArea");
  CHECK_THROWS_AS(e.symbolic_location("Cup", kKey, Role::Storage), Error);
}

TEST_CASE("the engine sees a model written after its first query") {
  auto s = scene();
  CostmapEngine e(s);
  CHECK(indices(e.query({"SpoonSoup", kKey, Role::Destination, {}, Weights::Learned})).size() == 3);
  put_model(s, kKey, "SpoonSoup", {comp(0, 1.0, -0.7, 1.0)});
  CHECK(indices(e.query({"SpoonSoup", kKey, Role::Destination, {}, Weights::Learned})) ==
        std::vector<int>{0});
  // Another connection's commit is seen too.
  test::TempDir dir("costmap");
  auto a = db::Store::open(dir.file("a.db"));
  put_model(a, kKey, "Cup", {comp(0, 1.0, 0, 0)});
  CostmapEngine ea(a);
  CHECK(ea.query({"Cup", kKey, Role::Destination, {}, Weights::Learned}).components.size() == 1);
  {
    auto b = db::Store::open(dir.file("a.db"));
    put_model(b, kKey, "Cup", {comp(0, 0.5, 0, 0), comp(1, 0.5, 1, 1)});
  }
  CHECK(ea.query({"Cup", kKey, Role::Destination, {}, Weights::Learned}).components.size() == 2);
}

TEST_CASE("resolve_key: a unique part defaults, several are a Conflict that lists them") {
  std::vector<Key> keys{{"KITCHEN", "ALICE", "BREAKFAST", "t1"},
                        {"KITCHEN", "BOB", "BREAKFAST", "t1"}};
  KeyFilter f;
  try {
    resolve_key(keys, f);
    FAIL("expected Conflict");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::Conflict);
    std::string m = e.what();
    CHECK(m.find("human") != std::string::npos);
    CHECK(m.find("ALICE") != std::string::npos);
    CHECK(m.find("BOB") != std::string::npos);
  }
  f.human = "BOB";
  CHECK(resolve_key(keys, f) == keys[1]);
  f.human = "CAROL";
  try {
    resolve_key(keys, f);
    FAIL("expected NotFound");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::NotFound);
  }
  auto s = scene();
  CHECK(resolve_key(s, {}) == kKey);
  auto empty = db::Store::open(":memory:");
  CHECK_THROWS_AS(resolve_key(empty, {}), Error);
}

TEST_CASE("surfaces: set_surface and the axis-aligned extent of its footprint") {
  auto s = db::Store::open(":memory:");
  set_surface(s, "KITCHEN", "IslandArea", -0.9175, 1.7925, 0.85, 0, 0.805, 2.455, 0.05);
  auto b = surface_extent(s, "KITCHEN", "IslandArea");
  REQUIRE(b.has_value());
  CHECK(b->xmin == Approx(-1.32));
  CHECK(b->xmax == Approx(-0.515));
  CHECK(b->ymin == Approx(0.565));
  CHECK(b->ymax == Approx(3.02));
  // Entity names fall back to the class before the last '_'.
  CHECK(surface_extent(s, "KITCHEN", "IslandArea_a1B2").has_value());
  CHECK_FALSE(surface_extent(s, "KITCHEN", "Sink").has_value());
  // Rotated by 90 degrees the footprint's sides swap; by 45 degrees a 2 x 1 box spans
  // (2 + 1) / sqrt(2) both ways.
  set_surface(s, "K", "T", 0, 0, 0, std::numbers::pi / 2, 2, 1, 0.1);
  auto r = surface_extent(s, "K", "T");
  CHECK(r->xmax == Approx(0.5));
  CHECK(r->ymax == Approx(1.0));
  set_surface(s, "K", "T", 0, 0, 0, std::numbers::pi / 4, 2, 1, 0.1);
  CHECK(surface_extent(s, "K", "T")->xmax == Approx(1.5 / std::sqrt(2.0)));
  CHECK_THROWS_AS(set_surface(s, "K", "T", 0, 0, 0, 0, 0, 1, 0), Error);
}

TEST_CASE("a model in a surface's frame is answered in the map frame where the surface stands") {
  auto s = db::Store::open(":memory:");
  // Surface T at (1, 2), turned by 90 degrees: its x axis is the map's y axis, so the
  // surface point (u, v) is the map point (1 - v, 2 + u).
  Model m;
  m.key = kKey;
  m.type = "Cup";
  m.frame = "surface";
  m.surface = "T";
  m.symbolic_location = "T";
  m.criterion = "fixed";
  m.n = 20;
  Component a = comp(0, 0.5, 0.1, 0.0), b = comp(1, 0.5, -0.1, 0.0);
  a.cov << 0.01, 0, 0, 0.0001;
  b.cov = a.cov;
  a.yaw_mu = 0;
  b.yaw_mu = 3.0;
  m.components = {a, b};
  save_model(s, m);
  CHECK_THROWS_AS(ask(s, "Cup", {}), Error);  // T's pose is unknown
  set_surface(s, "KITCHEN", "T", 1, 2, 0.8, std::numbers::pi / 2, 1, 1, 0.05);
  // A cup at the map point (1, 2.1) is at (0.1, 0) on T: it covers component 0.
  auto cm = ask(s, "Cup", {{"Cup", 1, 2.1}});
  REQUIRE(indices(cm) == std::vector<int>{1});
  const auto& c = cm.components[0];
  CHECK(c.mean.x() == Approx(1.0));
  CHECK(c.mean.y() == Approx(1.9));
  CHECK(c.cov(0, 0) == Approx(0.0001));
  CHECK(c.cov(1, 1) == Approx(0.01));
  CHECK(c.cov(0, 1) == Approx(0).margin(1e-12));
  CHECK(c.yaw_mu == Approx(3.0 + std::numbers::pi / 2 - 2 * std::numbers::pi));
  CHECK(cm.placed[0].x == 1.0);  // placed objects stay in the map frame
}

// ---- the thesis chapter-5 scenarios on the real CSV ----------------------------------

namespace {

struct Thesis {
  db::Store store = db::Store::open(":memory:");
  Key key;
  Model spoon, bowl;
  std::vector<int> bowl_to_spoon;  // nearest spoon mean per bowl component, recomputed here
};

std::optional<Thesis> thesis() {
  auto csv = test::shared_file("thesis_placements.csv");
  if (!csv) return std::nullopt;
  Thesis t;
  reasoner::import_csv(t.store, csv->string());
  LearnOptions lo;
  lo.arrangement = false;  // these are the thesis model's scenarios (SPEC §5)
  learn(t.store, lo);
  t.key = resolve_key(t.store, {});
  t.spoon = *load_model(t.store, t.key, "SpoonSoup", Role::Destination);
  t.bowl = *load_model(t.store, t.key, "BowlLarge", Role::Destination);
  for (const auto& b : t.bowl.components) {
    int best = -1;
    double bd = 1e300;
    for (const auto& s : t.spoon.components) {
      const double d = (b.mean - s.mean).norm();
      if (d < bd) {
        bd = d;
        best = s.index;
      }
    }
    t.bowl_to_spoon.push_back(best);
  }
  return t;
}

// The component a placed object at p covers, recomputed here: argmax w N(p).
int cover(const Model& m, const Eigen::Vector2d& p) {
  int best = -1;
  double bv = -1;
  for (const auto& c : m.components) {
    const Eigen::Vector2d d = p - c.mean;
    const double v =
        c.weight * std::exp(-0.5 * d.dot(c.cov.inverse() * d)) / std::sqrt(c.cov.determinant());
    if (v > bv) {
      bv = v;
      best = c.index;
    }
  }
  return best;
}

std::vector<int> all_but(const Model& m, std::set<int> drop) {
  std::vector<int> out;
  for (const auto& c : m.components)
    if (!drop.count(c.index)) out.push_back(c.index);
  return out;
}

}  // namespace

TEST_CASE("thesis chapter 5 scenarios on the real CSV") {
  auto t = thesis();
  if (!t) return;
  const auto& S = t->spoon;
  const auto& B = t->bowl;
  REQUIRE(S.components.size() >= 2);
  REQUIRE(B.components.size() >= 2);
  auto q = [&](std::vector<PlacedObject> placed, Weights w = Weights::Learned) {
    return query_costmap(t->store, {"SpoonSoup", t->key, Role::Destination, placed, w});
  };
  auto at = [](const std::string& type, const Component& c) {
    return PlacedObject{type, c.mean.x(), c.mean.y()};
  };

  SECTION("a. nothing placed: every component") {
    auto cm = q({});
    CHECK(indices(cm) == all_but(S, {}));
    double sum = 0;
    for (size_t i = 0; i < cm.components.size(); ++i) {
      CHECK(cm.components[i].weight == Approx(S.components[i].weight).margin(1e-12));
      sum += cm.components[i].weight;
    }
    CHECK(sum == Approx(1.0));
  }
  SECTION("b. one spoon at each component's mean: the other n-1") {
    for (const auto& c : S.components) {
      const int covered = cover(S, c.mean);
      auto cm = q({at("SpoonSoup", c)});
      CHECK(indices(cm) == all_but(S, {covered}));
      CHECK(cm.components.size() == S.components.size() - 1);
    }
  }
  SECTION("c. one bowl at component i's mean: exactly the related spoon") {
    for (const auto& b : B.components) {
      const int i = cover(B, b.mean);
      auto cm = q({at("BowlLarge", b)});
      CHECK(indices(cm) == std::vector<int>{t->bowl_to_spoon[i]});
      CHECK(cm.components.at(0).weight == 1.0);
    }
  }
  SECTION("d. that bowl plus its related spoon: the cut costmap") {
    for (const auto& b : B.components) {
      const int i = cover(B, b.mean);
      const auto& spoon = S.components[t->bowl_to_spoon[i]];
      const int covered = cover(S, spoon.mean);
      auto cm = q({at("BowlLarge", b), at("SpoonSoup", spoon)});
      CHECK(indices(cm) == all_but(S, {covered}));
    }
  }
  SECTION("e. two bowls at i and j: the two related spoons") {
    for (const auto& bi : B.components) {
      for (const auto& bj : B.components) {
        if (bj.index <= bi.index) continue;
        std::set<int> want{t->bowl_to_spoon[cover(B, bi.mean)],
                           t->bowl_to_spoon[cover(B, bj.mean)]};
        auto cm = q({at("BowlLarge", bi), at("BowlLarge", bj)});
        CHECK(indices(cm) == std::vector<int>(want.begin(), want.end()));
      }
    }
  }
  SECTION("f. every permutation of the placed list: an identical result") {
    std::vector<PlacedObject> placed{
        at("BowlLarge", B.components[0]),
        at("BowlLarge", B.components[1]),
        at("SpoonSoup", S.components[t->bowl_to_spoon[cover(B, B.components[0].mean)]]),
        {"Cup", -0.75, 1.5}};
    auto first = q(placed);
    std::vector<int> perm{0, 1, 2, 3};
    int n = 0;
    do {
      std::vector<PlacedObject> p;
      for (int i : perm) p.push_back(placed[i]);
      auto cm = q(p);
      CHECK(indices(cm) == indices(first));
      for (size_t i = 0; i < cm.components.size() && i < first.components.size(); ++i)
        CHECK(cm.components[i].weight == first.components[i].weight);
      ++n;
    } while (std::next_permutation(perm.begin(), perm.end()));
    CHECK(n == 24);
  }
  SECTION("g. every spoon component taken: the empty costmap") {
    std::vector<PlacedObject> placed;
    for (const auto& c : S.components) placed.push_back(at("SpoonSoup", c));
    auto cm = q(placed);
    CHECK(cm.components.empty());
    CHECK(cm.rule == CostmapRule::Empty);
  }
  SECTION("aliases: spoon given a bowl at (-0.75, 1.06)") {
    auto cm = query_costmap(
        t->store, {"spoon", t->key, Role::Destination, {{"bowl", -0.75, 1.06}}, Weights::Learned});
    CHECK(cm.type == "SpoonSoup");
    CHECK(indices(cm) == std::vector<int>{t->bowl_to_spoon[cover(B, {-0.75, 1.06})]});
  }
}
