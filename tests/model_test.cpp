// learner/model: models round-trip through the store unchanged.
#include "learner/model.h"

#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::learner;

TEST_CASE("a saved model and its relations read back field by field") {
  auto s = db::Store::open(":memory:");
  Model m;
  m.key = {"KITCHEN", "THOMAS", "TABLE-SETTING", "rectangular_table"};
  m.type = "BowlLarge";
  m.criterion = "silhouette";
  m.n = 40;
  m.score = 0.71;
  m.fingerprint = "abc";
  Component a;
  a.index = 0;
  a.weight = 0.25;
  a.mean = {-0.8, 1.2};
  a.cov << 0.01, 0.002, 0.002, 0.03;
  a.yaw_mu = 3.0;
  a.yaw_kappa = 12;
  a.yaw_var = 0.09;
  a.n = 10;
  Component b = a;
  b.index = 1;
  b.weight = 0.75;
  b.mean = {-1.0, 2.5};
  m.components = {a, b};
  save_model(s, m);
  CHECK(m.pk > 0);
  save_model(s, m);  // saving again replaces, never duplicates

  auto got = load_model(s, m.key, "BowlLarge", Role::Destination);
  REQUIRE(got.has_value());
  CHECK(got->n == 40);
  CHECK(*got->score == 0.71);
  REQUIRE(got->components.size() == 2);
  CHECK(got->components[1].weight == 0.75);
  CHECK(got->components[0].cov(1, 0) == 0.002);
  CHECK(got->components[0].cov(1, 1) == 0.03);
  CHECK(got->components[1].mean.y() == 2.5);
  CHECK_FALSE(load_model(s, m.key, "BowlLarge", Role::Storage).has_value());
  CHECK(load_models(s).size() == 1);
  CHECK(stored_keys(s) == std::vector<Key>{m.key});

  replace_relations(s, m.key, {{m.key, "BowlLarge", 0, "SpoonSoup", 2, 0.1}});
  auto rel = load_relations(s, m.key, "BowlLarge", "SpoonSoup");
  REQUIRE(rel.size() == 1);
  CHECK(rel[0].comp_b == 2);
  CHECK(load_relations(s, m.key, "SpoonSoup", "BowlLarge").empty());
  CHECK_THROWS_AS(parse_role("table"), Error);
}
