// learner/placement_query: one request and one answer for both models. On the thesis CSV
// (read at run time; skipped, visibly, when absent) the query answers as the two engines
// it replaces did, chooses the model by SPEC §8's rule, applies weights(uniform) under
// either model, and its arrangement picture carries the rule and the placed objects.
#include "learner/placement_query.h"

#include <cairo.h>

#include <cmath>
#include <filesystem>

#include "base/error.h"
#include "db/surfaces.h"
#include "learner/learn.h"
#include "learner/render.h"
#include "reasoner/csv.h"
#include "tests/cairo_support.h"
#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::learner;

namespace {

// The README's store: the thesis CSV, the island's extent, both models learned. Once per
// process (the arrangement fit is the slow part).
struct Thesis {
  db::Store store = db::Store::open(":memory:");
  Key key;
};

Thesis* thesis(bool arrangement = true) {
  static std::optional<Thesis> with, without;
  auto& t = arrangement ? with : without;
  if (t) return &*t;
  auto csv = test::shared_file("thesis_placements.csv");
  if (!csv) return nullptr;
  t.emplace();
  reasoner::import_csv(t->store, csv->string());
  // The README's `surface set KITCHEN IslandArea --x -0.9175 --y 1.7925 --sx 0.805 --sy 2.455`.
  db::set_surface(t->store, "KITCHEN", "IslandArea", -0.9175, 1.7925, 0, 0, 0.805, 2.455, 0);
  LearnOptions lo;
  lo.arrangement = arrangement;
  learn(t->store, lo);
  t->key = resolve_key(t->store, {});
  return &*t;
}

void same_components(const std::vector<Component>& a, const std::vector<Component>& b) {
  REQUIRE(a.size() == b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    INFO("component " << i);
    CHECK(a[i].index == b[i].index);
    CHECK(a[i].weight == b[i].weight);
    CHECK(a[i].mean == b[i].mean);
    CHECK(a[i].cov == b[i].cov);
    CHECK(a[i].yaw_mu == b[i].yaw_mu);
    CHECK(a[i].yaw_kappa == b[i].yaw_kappa);
  }
}

const PlacedInput kBowl{"BowlLarge", -0.75, 1.06, std::nullopt};
const PlacedInput kBowl2{"BowlLarge", -0.68, 1.77, std::nullopt};
const PlacedInput kSpoon{"SpoonSoup", -1.17, 0.95, std::nullopt};

}  // namespace

TEST_CASE("the thesis model answers through the query as CostmapEngine does") {
  Thesis* t = thesis();
  if (!t) return;
  PlacementEngine engine(t->store);
  CostmapEngine old(t->store);
  for (const Weights w : {Weights::Learned, Weights::Uniform}) {
    INFO("weights " << weights_name(w));
    const PlacementAnswer a = engine.query(
        {"spoon", t->key, Role::Destination, {kBowl, kBowl2, kSpoon}, ModelChoice::Thesis, w});
    const Costmap c = old.query(
        {"spoon",
         t->key,
         Role::Destination,
         {{"BowlLarge", -0.75, 1.06}, {"BowlLarge", -0.68, 1.77}, {"SpoonSoup", -1.17, 0.95}},
         w});
    CHECK(a.model == AnsweringModel::Thesis);
    CHECK_FALSE(a.has_keepout);
    CHECK(a.type == "SpoonSoup");
    CHECK(a.resolution.requested == "spoon");
    CHECK(a.resolution.candidates == c.resolution.candidates);
    CHECK(a.rule == "relation");  // README: "rule: relation via BowlLarge"
    CHECK(a.anchor == "BowlLarge");
    CHECK(a.surface == std::optional<std::string>("IslandArea"));
    REQUIRE(a.surface_box);
    CHECK(a.surface_box->xmin == Approx(-1.32));
    same_components(a.components, c.components);
    REQUIRE(a.placed.size() == c.placed.size());
    for (size_t i = 0; i < a.placed.size(); ++i) {
      CHECK(a.placed[i].type == c.placed[i].type);
      CHECK(a.placed[i].covers == c.placed[i].covers);
    }
    const Grid g = make_grid(a, 0.02), og = make_grid(c, 0.02);
    CHECK(g.cols == og.cols);
    CHECK(g.rows == og.rows);
    CHECK(g.values == og.values);
  }
  // Storage: the thesis model, whatever was asked for (the arrangement has no storage).
  const auto s = engine.query(
      {"BowlLarge", t->key, Role::Storage, {}, ModelChoice::Arrangement, Weights::Learned});
  CHECK(s.model == AnsweringModel::Thesis);
  CHECK(s.role == Role::Storage);
}

TEST_CASE("the arrangement model answers through the query as ArrangementEngine does") {
  Thesis* t = thesis();
  if (!t) return;
  PlacementEngine engine(t->store);
  ArrangementEngine old(t->store);
  const std::vector<PlacedInput> placed{
      kBowl, kBowl2, kSpoon, {"bowl", 100, 100, std::nullopt}};  // far off: ignored
  const PlacementAnswer a = engine.query(
      {"spoon", t->key, Role::Destination, placed, ModelChoice::Default, Weights::Learned});
  std::vector<PlacedPose> poses;
  for (const auto& p : placed) poses.push_back({p.type, p.x, p.y, p.yaw});
  const ArrangementCostmap c = old.query(t->key, "spoon", poses);

  CHECK(a.model == AnsweringModel::Arrangement);
  CHECK(a.type == "SpoonSoup");
  CHECK(a.rule == "started");
  CHECK(a.rule == c.rule);
  same_components(a.components, c.components);
  CHECK(a.seat_of == c.seat_of);
  REQUIRE(a.has_keepout);
  CHECK(a.footprint.length == c.footprint.length);
  REQUIRE(a.keepout.size() == 4);  // every placed object, the ignored one too
  for (size_t i = 0; i < a.keepout.size(); ++i) {
    CHECK(a.keepout[i].x == c.keepout[i].x);
    CHECK(a.keepout[i].y == c.keepout[i].y);
    CHECK(a.keepout[i].footprint.length == c.keepout[i].footprint.length);
  }
  // The ignored object as the caller named it; the others with the seat that explains them.
  REQUIRE(a.ignored.size() == 1);
  CHECK(a.ignored[0].type == "bowl");
  CHECK(a.ignored[0].x == 100);
  REQUIRE(a.placed.size() == 3);
  CHECK(a.placed[0].type == "BowlLarge");
  CHECK(a.placed[2].type == "SpoonSoup");
  CHECK(a.placed[0].covers >= 0);
  CHECK(a.placed[0].covers != a.placed[1].covers);  // two bowls, two seats
  // Started settings: both bowls' seats lack a spoon, the spoon's seat is not offered.
  for (const int s : a.seat_of) CHECK((s == a.placed[0].covers || s == a.placed[1].covers));
  CHECK(a.anchor == "BowlLarge");
  CHECK(a.surface == std::optional<std::string>("IslandArea"));

  // Its grid is the arrangement's: tails cut, masked where the spoon would touch a bowl.
  const Grid g = make_grid(a, 0.01);
  Costmap tmp;
  tmp.components = c.components;
  tmp.surface_box = old.surface_box(t->key);
  Grid og = make_grid(tmp, 0.01, kArrangementNegligible);
  mask_grid(og, c.components, c.footprint, c.keepout);
  CHECK(g.values == og.values);
  // A spoon centred closer to a bowl's centre than the bowl's radius plus half the spoon's
  // width overlaps it at any yaw: every such cell is 0.
  const double reach = a.keepout[0].footprint.length / 2 + a.footprint.width / 2;
  int near = 0;
  for (int row = 0; row < g.rows; ++row)
    for (int col = 0; col < g.cols; ++col) {
      const auto c = g.centre(row, col);
      if (std::hypot(c.x() - kBowl.x, c.y() - kBowl.y) >= reach) continue;
      ++near;
      CHECK(g.at(row, col) == 0);
    }
  CHECK(near > 0);
  CHECK(*std::max_element(g.values.begin(), g.values.end()) == 1);

  // Samples avoid the keep-out (sample_pose is the arrangement's keep-out sampling).
  Sampler smp(5);
  for (int i = 0; i < 50; ++i) {
    const auto p = sample_pose(a, smp);
    REQUIRE(p);
    CHECK_FALSE(overlaps_keepout(a.footprint, *p, a.keepout));
  }
}

TEST_CASE("which model answers: arrangement by default once learned, destinations only") {
  Thesis* t = thesis();
  if (!t) return;
  PlacementEngine engine(t->store);
  auto req = [&](Role role, ModelChoice m) {
    return PlacementRequest{"spoon", t->key, role, {kBowl}, m, Weights::Learned};
  };
  CHECK(engine.choose_model(req(Role::Destination, ModelChoice::Default)) ==
        AnsweringModel::Arrangement);
  CHECK(engine.choose_model(req(Role::Destination, ModelChoice::Thesis)) == AnsweringModel::Thesis);
  CHECK(engine.choose_model(req(Role::Destination, ModelChoice::Arrangement)) ==
        AnsweringModel::Arrangement);
  CHECK(engine.choose_model(req(Role::Storage, ModelChoice::Default)) == AnsweringModel::Thesis);
  CHECK(engine.choose_model(req(Role::Storage, ModelChoice::Arrangement)) ==
        AnsweringModel::Thesis);
  CHECK(engine.query(req(Role::Destination, ModelChoice::Default)).model ==
        AnsweringModel::Arrangement);
  CHECK(engine.query(req(Role::Destination, ModelChoice::Thesis)).model == AnsweringModel::Thesis);

  // Without a learned arrangement the default is the thesis model, and asking for the
  // arrangement is NotFound.
  Thesis* bare = thesis(false);
  REQUIRE(bare);
  PlacementEngine e2(bare->store);
  auto r2 = req(Role::Destination, ModelChoice::Default);
  r2.key = bare->key;
  CHECK(e2.query(r2).model == AnsweringModel::Thesis);
  r2.model = ModelChoice::Arrangement;
  try {
    e2.query(r2);
    FAIL("model(arrangement) without an arrangement answered");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::NotFound);
  }

  CHECK(parse_model_choice("thesis") == ModelChoice::Thesis);
  CHECK(parse_model_choice("arrangement") == ModelChoice::Arrangement);
  CHECK(parse_model_choice("auto") == ModelChoice::Default);
  CHECK_THROWS_AS(parse_model_choice("both"), Error);
}

TEST_CASE("weights(uniform) under the arrangement model: 1/n each, the same components") {
  Thesis* t = thesis();
  if (!t) return;
  PlacementEngine engine(t->store);
  for (const auto& placed : {std::vector<PlacedInput>{}, std::vector<PlacedInput>{kBowl, kBowl2}}) {
    INFO(placed.size() << " placed");
    const auto l = engine.query(
        {"spoon", t->key, Role::Destination, placed, ModelChoice::Default, Weights::Learned});
    const auto u = engine.query(
        {"spoon", t->key, Role::Destination, placed, ModelChoice::Default, Weights::Uniform});
    REQUIRE(u.model == AnsweringModel::Arrangement);
    REQUIRE(u.components.size() == l.components.size());
    REQUIRE(u.components.size() > 1);
    bool learned_differ = false;
    for (size_t i = 0; i < u.components.size(); ++i) {
      CHECK(u.components[i].weight == Approx(1.0 / u.components.size()));
      CHECK(u.components[i].mean == l.components[i].mean);
      learned_differ = learned_differ || l.components[i].weight != l.components[0].weight;
    }
    CHECK(learned_differ);  // else this would not show that uniform changed anything
  }
}

TEST_CASE("the arrangement picture carries the title, the rule and the placed objects") {
  Thesis* t = thesis();
  if (!t) return;
  PlacementEngine engine(t->store);
  const auto a = engine.query(
      {"SpoonSoup", t->key, Role::Destination, {kBowl}, ModelChoice::Default, Weights::Learned});
  REQUIRE(a.model == AnsweringModel::Arrangement);
  const PictureText w = picture_text(a);
  CHECK(w.title == "SpoonSoup (destination)");
  CHECK(w.model == "arrangement model");
  CHECK(w.rule == "rule: started via BowlLarge   on: IslandArea");
  CHECK(w.placed_count == "placed objects (1)");
  REQUIRE(w.placed.size() == 1);
  CHECK(w.placed[0] == fmt::format("BowlLarge (seat {})", a.placed[0].covers));

  // The bowl is drawn where it stands: its cross over the masked (white) cells. Map px =
  // 30 + (x - xmin) * s with the island's box and the picture's 5 cm padding (every
  // component of the started seat lies on the island).
  test::TempDir dir("placement_query");
  const Grid g = make_grid(a, 0.01);
  RenderOptions o;
  o.samples = 0;
  o.pixels_per_metre = 300;
  render_png(a, g, dir.file("a.png"), o);
  render_svg(a, g, dir.file("a.svg"), o);
  CHECK(std::filesystem::file_size(dir.file("a.svg")) > 2000);
  auto* img = cairo_image_surface_create_from_png(dir.file("a.png").c_str());
  REQUIRE(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS);
  auto pixel = [&](double x, double y) {
    const int px = static_cast<int>(30 + (x - (-1.37)) * 300);
    const int py = static_cast<int>(30 + (3.07 - y) * 300);
    const unsigned char* d = cairo_image_surface_get_data(img);
    const auto* p =
        reinterpret_cast<const uint32_t*>(d + py * cairo_image_surface_get_stride(img)) + px;
    return static_cast<int>(((*p >> 16) & 255) + ((*p >> 8) & 255) + (*p & 255));
  };
  CHECK(pixel(kBowl.x, kBowl.y) < 600);         // the cross
  CHECK(pixel(kBowl.x + 0.05, kBowl.y) < 740);  // the keep-out's shade, not white paper
  CHECK(pixel(-1.2, 2.9) > 700);                // empty table
  cairo_surface_destroy(img);

  // The thesis picture says its rule too (the words are one function for both models).
  const auto th = engine.query(
      {"SpoonSoup", t->key, Role::Destination, {kBowl}, ModelChoice::Thesis, Weights::Learned});
  CHECK(picture_text(th).rule == "rule: relation via BowlLarge   on: IslandArea");
  CHECK(picture_text(th).model == "thesis model");
}
