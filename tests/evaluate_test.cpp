// placekb evaluate (issue 6): the generator's ground truth is recovered by learning, the
// held-out fit beats a uniform table on structured data and does not on data without
// structure (--seats-random), the table-setting simulation, and footprint overlaps.
//
// Expected values come from outside the code under test: seat centres and the table from
// the generator's ground truth / issue 6, overlaps from hand geometry.
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "base/error.h"
#include "db/surfaces.h"
#include "generator/generator.h"
#include "ingest/ingest.h"
#include "learner/evaluate.h"
#include "learner/learn.h"
#include "learner/model.h"
#include "reasoner/csv.h"
#include "reasoner/placements.h"
#include "tests/fault_support.h"
#include "tests/test_support.h"

namespace gen = placekb::generator;
namespace lr = placekb::learner;
using placekb::db::Store;

namespace {

constexpr double kPi = std::numbers::pi;
// The island table of issue 6.
constexpr double kX0 = -1.32, kX1 = -0.515, kY0 = 0.565, kY1 = 3.02;

struct Generated {
  placekb::test::TempDir dir{"evaluate"};
  gen::GroundTruth truth;
  Store store;
};

// A store with `episodes` generated episodes ingested and learned.
std::unique_ptr<Generated> make_store(int episodes, uint64_t seed, bool seats_random) {
  auto g = std::make_unique<Generated>();
  gen::GenOptions go;
  go.out_dir = g->dir.file("episodes");
  go.episodes = episodes;
  go.seed = seed;
  go.seats_random = seats_random;
  g->truth = gen::generate(go);
  g->store = Store::open(g->dir.file("store.db"));
  placekb::ingest::ingest_paths(g->store, {go.out_dir}, {});
  placekb::reasoner::refresh_placements(g->store);  // learn() no longer extracts (issue 16)
  lr::learn(g->store);
  return g;
}

// One structured and one random store for the whole file (generation and ingest are
// the slow part).
Generated& structured() {
  static auto g = make_store(36, 11, false);
  return *g;
}
Generated& random_seats() {
  static auto g = make_store(24, 5, true);
  return *g;
}

lr::Key generator_key() {
  return {gen::kKitchen, gen::kHuman, gen::kContext, gen::kTable};
}

std::vector<lr::SeatTruth> truth_seats() {
  std::vector<lr::SeatTruth> s;
  for (const auto& t : gen::seats()) s.push_back({t.name, t.x, t.y, t.facing});
  return s;
}

lr::Pose pose(double x, double y, double yaw = 0) {
  return {x, y, yaw};
}

}  // namespace

TEST_CASE("learned BowlLarge destination means lie within 5 cm of the generated seats") {
  auto* g = &structured();
  std::set<int> used;
  for (const auto& e : g->truth.episodes)
    for (int s : e.seats) used.insert(s);
  REQUIRE(used.size() == gen::seats().size());  // 36 episodes use every seat

  auto m = lr::load_model(g->store, generator_key(), "BowlLarge", lr::Role::Destination);
  REQUIRE(m);
  REQUIRE(!m->components.empty());
  // Every learned mean is at some seat, and every seat has a learned mean.
  for (const auto& c : m->components) {
    double best = 1e9;
    for (const auto& s : gen::seats())
      best = std::min(best, std::hypot(c.mean.x() - s.x, c.mean.y() - s.y));
    INFO("component " << c.index << " at (" << c.mean.x() << ", " << c.mean.y() << ")");
    CHECK(best < 0.05);
  }
  for (int si : used) {
    const auto& s = gen::seats()[static_cast<size_t>(si)];
    double best = 1e9;
    for (const auto& c : m->components)
      best = std::min(best, std::hypot(c.mean.x() - s.x, c.mean.y() - s.y));
    INFO("seat " << s.name);
    CHECK(best < 0.05);
  }
}

TEST_CASE("held-out fit beats the uniform table on generated data, not on random seats") {
  lr::EvalOptions o;
  o.simulate = false;
  o.arrangement = false;  // the thesis model's property; the arrangement's is checked on the CSV

  auto* g = &structured();
  const auto r = lr::evaluate(g->store, o);
  REQUIRE(r.fit);
  CHECK(r.fit->method == "leave-one-episode-out");
  CHECK(r.fit->folds == 36);
  // Every destination is on the island table, whose surface the generator declares: the
  // baseline is the uniform density over the table box.
  const double uniform = -std::log((kX1 - kX0) * (kY1 - kY0));
  CHECK(r.fit->overall.uniform == Approx(uniform).epsilon(1e-3));
  REQUIRE(r.fit->types.count("BowlLarge"));
  CHECK(r.fit->overall.scored > 100);
  const auto& ov = r.fit->overall;
  INFO("structured: mean gain silhouette " << ov.silhouette - ov.uniform << ", bic "
                                           << ov.bic - ov.uniform << "; median gain silhouette "
                                           << ov.silhouette_median - ov.uniform << ", bic "
                                           << ov.bic_median - ov.uniform);
  // A 2 cm scatter around a learned mean has a log density near ln(1/(2 pi 0.02^2)) - 1
  // = 5 nats, 5.7 above the uniform table. The mean is dragged down by held-out
  // placements far from every (over-tight) component, the median is not.
  CHECK(ov.silhouette - ov.uniform > 1.0);
  CHECK(ov.silhouette_median - ov.uniform > 3.0);
  CHECK(ov.bic_median - ov.uniform > 3.0);
  CHECK(ov.silhouette_wins > 80);
  const auto& bowl = r.fit->types.at("BowlLarge");
  CHECK(bowl.silhouette - bowl.uniform > 2.0);
  CHECK(bowl.silhouette_k == Approx(4.0));  // four seats

  // Destinations uniform on the table (5 cm from the edges): nothing to learn. The best
  // possible gain is ln(table area / inner area) = 0.17 nats; the mixtures must not beat
  // the baseline by more than 0.5, in the mean or the median.
  auto* rnd = &random_seats();
  const auto rr = lr::evaluate(rnd->store, o);
  REQUIRE(rr.fit);
  const auto& rv = rr.fit->overall;
  INFO("random: mean gain silhouette " << rv.silhouette - rv.uniform << ", bic "
                                       << rv.bic - rv.uniform << "; median gain silhouette "
                                       << rv.silhouette_median - rv.uniform << ", bic "
                                       << rv.bic_median - rv.uniform);
  CHECK(rv.scored > 100);
  CHECK(rv.silhouette - rv.uniform < 0.5);
  CHECK(rv.bic - rv.uniform < 0.5);
  CHECK(rv.silhouette_median - rv.uniform < 0.5);
  CHECK(rv.bic_median - rv.uniform < 0.5);
}

TEST_CASE("table-setting simulation on generated data: on the table, spoons right of bowls") {
  auto* g = &structured();
  lr::EvalOptions o;
  o.fit = false;
  o.runs = 20;
  o.seats_truth = truth_seats();
  const auto r = lr::evaluate(g->store, o);
  REQUIRE(r.sim);
  const auto& s = *r.sim;
  CHECK(s.requested == 20 * 4 * 3);
  CHECK(s.placed == s.requested);  // bowls, spoons and cups have a component per seat
  CHECK(s.table.xmin == Approx(kX0).margin(1e-6));
  CHECK(s.table.xmax == Approx(kX1).margin(1e-6));
  CHECK(s.table.ymin == Approx(kY0).margin(1e-6));
  CHECK(s.table.ymax == Approx(kY1).margin(1e-6));
  CHECK(s.on_table_pct() > 95);
  CHECK(s.spoons == 20 * 4);
  INFO("spoons right of their bowl: " << s.spoon_pct() << " %");
  CHECK(s.spoon_pct() > 50);

  // The same seed gives the same plan; another seed another one.
  placekb::learner::PlacementEngine engine(g->store);
  lr::Sampler a(3), b(3), c(4);
  const auto thesis = lr::ModelChoice::Thesis;
  const auto pa = lr::plan_table(engine, generator_key(), 4, o.objects, a, thesis, 1.0);
  const auto pb = lr::plan_table(engine, generator_key(), 4, o.objects, b, thesis, 1.0);
  const auto pc = lr::plan_table(engine, generator_key(), 4, o.objects, c, thesis, 1.0);
  REQUIRE(pa.size() == 12);
  REQUIRE(pb.size() == 12);
  bool differs = false;
  for (size_t i = 0; i < pa.size(); ++i) {
    CHECK(pa[i].pose.x == pb[i].pose.x);
    CHECK(pa[i].pose.y == pb[i].pose.y);
    differs = differs || pa[i].pose.x != pc[i].pose.x;
  }
  CHECK(differs);
  // Four bowls at four different seats: the cut costmap never proposes a taken seat.
  std::set<size_t> bowl_seats;
  for (const auto& p : pa) {
    if (p.name != "bowl") continue;
    CHECK(p.type == "BowlLarge");
    size_t best = 0;
    for (size_t i = 0; i < gen::seats().size(); ++i)
      if (std::hypot(gen::seats()[i].x - p.pose.x, gen::seats()[i].y - p.pose.y) <
          std::hypot(gen::seats()[best].x - p.pose.x, gen::seats()[best].y - p.pose.y))
        best = i;
    bowl_seats.insert(best);
  }
  CHECK(bowl_seats.size() == 4);
}

TEST_CASE("spoons land right of their bowl less often when seats are random") {
  auto* g = &random_seats();
  lr::EvalOptions o;
  o.fit = false;
  o.runs = 20;
  o.seats_truth = truth_seats();
  const auto r = lr::evaluate(g->store, o);
  REQUIRE(r.sim);
  INFO("spoons right of their bowl: " << r.sim->spoon_pct() << " %");
  CHECK(r.sim->spoon_pct() < 20);
}

TEST_CASE("footprint overlaps by hand geometry") {
  using S = lr::Footprint::Shape;
  const lr::Footprint circle{S::Circle, 0.10, 0.10};
  const lr::Footprint stick{S::Box, 0.20, 0.02};
  // Circles of radius 5 cm: overlap below 10 cm between centres.
  CHECK(lr::footprints_overlap(circle, pose(0, 0), circle, pose(0.09, 0)));
  CHECK_FALSE(lr::footprints_overlap(circle, pose(0, 0), circle, pose(0.11, 0)));
  // A stick along x ends at x = 0.1; a circle centred 4 cm beyond reaches it, 6 cm not.
  CHECK(lr::footprints_overlap(stick, pose(0, 0), circle, pose(0.14, 0)));
  CHECK_FALSE(lr::footprints_overlap(stick, pose(0, 0), circle, pose(0.16, 0)));
  CHECK(lr::footprints_overlap(circle, pose(0.14, 0), stick, pose(0, 0)));  // symmetric
  // Turned by 90 degrees the same stick spans y instead: the circle at (0.14, 0) is clear,
  // one at (0, 0.14) is not.
  CHECK_FALSE(lr::footprints_overlap(stick, pose(0, 0, kPi / 2), circle, pose(0.14, 0)));
  CHECK(lr::footprints_overlap(stick, pose(0, 0, kPi / 2), circle, pose(0, 0.14)));
  // Two sticks crossing as a plus sign overlap.
  CHECK(lr::footprints_overlap(stick, pose(0, 0), stick, pose(0, 0, kPi / 2)));
  // A stick at 45 degrees above a horizontal one: its lowest corner is at
  // y0 - 0.1 sin45 - 0.01 cos45 = y0 - 0.0778, against the other's top at y = 0.01.
  CHECK(lr::footprints_overlap(stick, pose(0, 0), stick, pose(0, 0.08, kPi / 4)));
  CHECK_FALSE(lr::footprints_overlap(stick, pose(0, 0), stick, pose(0, 0.095, kPi / 4)));
  // Side by side, 3 cm apart: clear (widths 2 cm).
  CHECK_FALSE(lr::footprints_overlap(stick, pose(0, 0), stick, pose(0, 0.03)));
}

TEST_CASE("footprint tables: defaults, the * fallback and a user CSV") {
  auto t = lr::default_footprints();
  CHECK(lr::footprint_of(t, "BowlLarge").shape == lr::Footprint::Shape::Circle);
  CHECK(lr::footprint_of(t, "NoSuchThing").length == Approx(0.10));
  placekb::test::TempDir dir("footprints");
  {
    std::ofstream f(dir.file("fp.csv"));
    f << "type,shape,length,width\nBowlLarge,box,0.3,0.2\nTray,circle,0.4\n";
  }
  auto u = lr::read_footprints(dir.file("fp.csv"), t);
  CHECK(lr::footprint_of(u, "BowlLarge").shape == lr::Footprint::Shape::Box);
  CHECK(lr::footprint_of(u, "BowlLarge").width == Approx(0.2));
  CHECK(lr::footprint_of(u, "Tray").length == Approx(0.4));
  CHECK(lr::footprint_of(u, "Cup").length == Approx(t.at("Cup").length));
  {
    std::ofstream f(dir.file("bad.csv"));
    f << "type,shape,length,width\nBowlLarge,hexagon,0.3,0.2\n";
  }
  try {
    lr::read_footprints(dir.file("bad.csv"), t);
    FAIL("no error");
  } catch (const placekb::Error& e) {
    CHECK(e.kind() == placekb::Error::Kind::InvalidInput);
    CHECK(std::string(e.what()).find("bad.csv:2") != std::string::npos);
  }
}

TEST_CASE("held-out fit on the thesis CSV uses K folds by rows") {
  auto csv = placekb::test::shared_file("thesis_placements.csv");
  if (!csv) return;
  placekb::test::TempDir dir("evaluate_csv");
  auto store = Store::open(dir.file("store.db"));
  placekb::reasoner::import_csv(store, csv->string());
  lr::EvalOptions o;
  o.simulate = false;
  o.arrangement = false;  // the thesis model's folds; the arrangement's case is below
  o.folds = 5;
  const auto r = lr::evaluate(store, o);
  REQUIRE(r.fit);
  CHECK(r.fit->method == "k-fold");
  CHECK(r.fit->folds == 5);
  // All 357 rows are on IslandArea and each is held out exactly once: scored, or counted
  // as unscored when its type has too few training rows in that fold.
  CHECK(r.fit->overall.scored + r.fit->unscored == 357);
  CHECK(r.fit->box_source.at("IslandArea") == "placements");
  INFO("median " << r.fit->overall.silhouette_median << " against " << r.fit->overall.uniform);
  CHECK(r.fit->overall.silhouette_median > r.fit->overall.uniform + 1.0);
}

// Issue 12's held-out targets for the arrangement model, measured as the issue measures
// them: 10 folds by rows, the table set to IslandArea's extent (so the uniform baseline
// is the table's): 1.5 nats over uniform, above the thesis model's mean and median, and
// every type with at least 20 rows above uniform in the mean.
TEST_CASE("arrangement model on the thesis CSV: the held-out targets of issue 12") {
  auto csv = placekb::test::shared_file("thesis_placements.csv");
  if (!csv) return;
  placekb::test::TempDir dir("evaluate_arr");
  auto store = Store::open(dir.file("store.db"));
  placekb::reasoner::import_csv(store, csv->string());
  placekb::db::set_surface(store, "KITCHEN", "IslandArea", -0.9175, 1.7925, 0, 0, 0.805, 2.455,
                           0.05);
  lr::EvalOptions o;
  o.simulate = false;
  o.folds = 10;
  const auto r = lr::evaluate(store, o);
  REQUIRE(r.fit);
  CHECK(r.fit->box_source.at("IslandArea") == "surfaces");
  const auto& all = r.fit->overall;
  INFO("arrangement mean " << all.arrangement << " median " << all.arrangement_median
                           << ", thesis mean " << all.silhouette << " median "
                           << all.silhouette_median << ", uniform " << all.uniform);
  CHECK(all.arrangement > all.uniform + 1.5);
  CHECK(all.arrangement > all.silhouette);
  CHECK(all.arrangement_median > all.silhouette_median);
  for (const auto& [type, t] : r.fit->types) {
    if (t.scored < 20) continue;
    INFO(type);
    CHECK(t.arrangement > t.uniform);
  }
}

// evaluate's planner (learner::plan_table with the default model: the arrangement where
// learned, with keep-out sampling) and examples/set_table.pl are two definitions of one
// loop; they must propose the same table. Both sample from the same seeded generator
// (costmap_seed/1 reseeds the thread's learner::Sampler), so pose for pose, to the bit,
// each with its default spread (evaluate's EvalOptions, set_table.pl's own).
TEST_CASE("plan_table (default model) and examples/set_table.pl set the same table for a seed") {
  auto& g = structured();
  const std::vector<std::string> objects = {"bowl", "spoon", "cup"};
  placekb::learner::PlacementEngine engine(g.store);
  REQUIRE(engine.arrangement().arrangement(generator_key()) != nullptr);
  lr::Sampler sampler(7);
  const auto cpp = lr::plan_table(engine, generator_key(), 4, objects, sampler,
                                  lr::ModelChoice::Default, lr::EvalOptions{}.spread);
  for (const auto& p : cpp) CHECK(p.arrangement);

  placekb::test::TempDir dir("planner_agree");
  const std::string out = dir.file("plan.txt");
  const std::string goal = fmt::format(
      "use_module(library(placekb)), use_module('{}/examples/set_table'), "
      "placekb_open('{}', [read_only(true)]), costmap_seed(7), "
      "set_table:set_table(4, [bowl, spoon, cup], [], Plan), "
      "forall(member(step(R, O, P), Plan), "
      "  ( P = pose(X, Y, Yaw) -> format('~w ~w ~17e ~17e ~17e~n', [R, O, X, Y, Yaw]) "
      "  ; format('~w ~w none~n', [R, O]) )), halt",
      PLACEKB_SOURCE_DIR, g.dir.file("store.db"));
  const char* swipl =
      std::getenv("PLACEKB_SWIPL") ? std::getenv("PLACEKB_SWIPL") : "/usr/bin/swipl";
  const int rc = placekb::test::run(
      {swipl, "-q", "-p", std::string("library=") + PLACEKB_SOURCE_DIR + "/prolog", "-p",
       std::string("foreign=") + PLACEKB_BUILD_DIR + "/lib", "-g", goal, "-t", "halt(1)"},
      out);
  const std::string text = placekb::test::slurp(out);
  INFO("swipl exit " << rc << ":\n" << text);
  REQUIRE(rc == 0);

  std::istringstream lines(text);
  size_t i = 0;
  for (std::string line; std::getline(lines, line); ++i) {
    REQUIRE(i < cpp.size());
    std::istringstream f(line);
    int round = 0;
    std::string name, x;
    f >> round >> name >> x;
    INFO("step " << i << ": " << line);
    CHECK(round == cpp[i].round + 1);  // set_table.pl counts rounds from 1
    CHECK(name == cpp[i].name);
    REQUIRE((x != "none") == cpp[i].placed);
    if (x == "none") continue;
    double y = 0, yaw = 0;
    f >> y >> yaw;
    CHECK(std::stod(x) == cpp[i].pose.x);
    CHECK(y == cpp[i].pose.y);
    CHECK(yaw == cpp[i].pose.yaw);
  }
  CHECK(i == cpp.size());
}
