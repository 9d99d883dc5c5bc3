// learner/learn: model building on the real thesis data and persistence by fingerprint.
#include "learner/learn.h"

#include <map>
#include <set>

#include <fstream>
#include <regex>
#include <sstream>

#include "learner/arrangement.h"
#include "reasoner/csv.h"
#include "tests/sklearn_ref.h"

using namespace placekb;
using namespace placekb::learner;

namespace {

const Key kThesisKey{"KITCHEN", "THOMAS", "TABLE-SETTING", "rectangular_table"};

std::optional<db::Store> thesis_store(const test::TempDir& dir) {
  auto csv = test::shared_file("thesis_placements.csv");
  if (!csv) return std::nullopt;
  auto s = db::Store::open(dir.file("t.db"));
  reasoner::import_csv(s, csv->string());
  return s;
}

// Destination points of one type, read straight from the placements table.
Points destination_points(const db::Store& s, const std::string& type) {
  auto q = s.prepare("SELECT to_x, to_y FROM placements WHERE type = ? AND complete = 1");
  q.bind(1, type);
  std::vector<std::pair<double, double>> v;
  while (q.step()) v.emplace_back(q.real(0), q.real(1));
  Points X(static_cast<Eigen::Index>(v.size()), 2);
  for (size_t i = 0; i < v.size(); ++i)
    X.row(static_cast<Eigen::Index>(i)) << v[i].first, v[i].second;
  return X;
}

}  // namespace

TEST_CASE("thesis CSV: k per type, four seats for BowlLarge and SpoonSoup") {
  test::TempDir dir("learn");
  auto s = thesis_store(dir);
  if (!s) return;
  LearnReport r = learn(*s, {});
  CHECK(r.models.size() == 20);  // 10 types x {storage, destination}
  CHECK(r.refit == 20);
  CHECK(r.reused == 0);
  fmt::print("| type | n | k (destination) | silhouette | mean log-likelihood | weights |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- |\n");
  for (const auto& m : r.models) {
    if (m.role != Role::Destination) continue;
    fmt::print("| {} | {} | {} | {:.4f} | {:.4f} | {:.3f} |\n", m.type, m.n, m.k,
               m.score.value_or(0), m.log_likelihood.value_or(0), fmt::join(m.weights, " "));
  }
  std::map<std::string, ModelSummary> dest;
  for (const auto& m : r.models) {
    if (m.role == Role::Destination) dest.emplace(m.type, m);
    if (m.role == Role::Storage) {
      CHECK(m.k == 1);
      CHECK(!m.score);
    }
  }
  CHECK(dest.at("BowlLarge").k == 4);
  CHECK(dest.at("SpoonSoup").k == 4);
  CHECK(dest.at("BowlLarge").n == 40);
  CHECK(dest.at("SpoonSoup").n == 53);
  for (const auto& [t, m] : dest) {
    CHECK(m.symbolic_location == std::optional<std::string>("IslandArea"));
    double w = 0;
    for (double x : m.weights) w += x;
    CHECK(w == Approx(1.0));
  }
  // scikit-learn's selection (KMeans n_init=10 + silhouette_score) on the same points.
  for (const char* type : {"BowlLarge", "SpoonSoup"}) {
    Points X = destination_points(*s, type);
    test::write_points(dir.file("X.txt"), X);
    auto ref = test::sklearn_ref(fmt::format("select {} silhouette 9 0", dir.file("X.txt")));
    REQUIRE(ref.size() == 1);
    CHECK(static_cast<int>(ref[0]) == 4);
  }
  // Storage symbolic locations: the drawer each type came from.
  auto bowl_storage = load_model(*s, kThesisKey, "BowlLarge", Role::Storage);
  REQUIRE(bowl_storage);
  CHECK(bowl_storage->symbolic_location ==
        std::optional<std::string>("IslandDrawerBottomLeft_nhwy"));
}

TEST_CASE("thesis CSV: BowlLarge <-> SpoonSoup relations pair each bowl seat with its spoon") {
  test::TempDir dir("learn");
  auto s = thesis_store(dir);
  if (!s) return;
  learn(*s, {});
  auto bowl = load_model(*s, kThesisKey, "BowlLarge", Role::Destination);
  auto spoon = load_model(*s, kThesisKey, "SpoonSoup", Role::Destination);
  REQUIRE(bowl);
  REQUIRE(spoon);
  auto rel = load_relations(*s, kThesisKey, "BowlLarge", "SpoonSoup");
  REQUIRE(rel.size() == bowl->components.size());
  std::set<int> spoons;
  for (const auto& r : rel) {
    // The nearest-mean rule, recomputed here from the stored means.
    const auto& a = bowl->components.at(static_cast<size_t>(r.comp_a));
    int nearest = -1;
    double best = 1e300;
    for (const auto& b : spoon->components) {
      double d = std::hypot(a.mean.x() - b.mean.x(), a.mean.y() - b.mean.y());
      if (d < best) best = d, nearest = b.index;
    }
    CHECK(r.comp_b == nearest);
    CHECK(r.distance == Approx(best));
    CHECK(r.distance < 0.35);  // a spoon lies beside its bowl, not at another seat
    spoons.insert(r.comp_b);
    fmt::print("BowlLarge {} <-> SpoonSoup {} ({:.3f} m)\n", r.comp_a, r.comp_b, r.distance);
  }
  CHECK(spoons.size() == 4);  // four seats, four different spoons
  auto back = load_relations(*s, kThesisKey, "SpoonSoup", "BowlLarge");
  CHECK(back.size() == spoon->components.size());
  for (const auto& c : bowl->components) {
    CHECK(c.n > 0);
    CHECK(c.yaw_kappa > 0);
  }
}

TEST_CASE("a second learn reuses everything; a change refits only what it touches") {
  test::TempDir dir("learn");
  auto s = thesis_store(dir);
  if (!s) return;
  LearnReport first = learn(*s, {});
  REQUIRE(first.refit == 20);
  LearnReport second = learn(*s, {});
  CHECK(second.refit == 0);
  CHECK(second.reused == 20);
  CHECK(second.removed == 0);

  // Move one bowl's destination: only BowlLarge's destination model changes.
  s->exec(
      "UPDATE placements SET to_x = to_x + 0.01 WHERE pk = "
      "(SELECT min(pk) FROM placements WHERE type = 'BowlLarge')");
  LearnReport third = learn(*s, {});
  CHECK(third.refit == 1);
  CHECK(third.reused == 19);
  for (const auto& m : third.models)
    CHECK(m.refit == (m.type == "BowlLarge" && m.role == Role::Destination));

  // A second table (a new key, like a newly ingested episode): its two models fit, the
  // thesis key's 20 are reused.
  s->exec(
      "INSERT INTO placements(source, source_row, kitchen, human, context, table_name, type, "
      "from_location, from_x, from_y, from_yaw, to_location, to_x, to_y, to_yaw, complete) "
      "SELECT 'copy', source_row, kitchen, human, context, 'round_table', type, from_location, "
      "from_x, from_y, from_yaw, to_location, to_x, to_y, to_yaw, 1 FROM placements "
      "WHERE type = 'Cup'");
  LearnReport fourth = learn(*s, {});
  CHECK(fourth.refit == 2);
  CHECK(fourth.reused == 20);

  // A type that drops below min-samples loses its models (and relations), but only when
  // asked for (SPEC §11): without replace, learn refuses, names them and changes nothing.
  s->exec(
      "DELETE FROM placements WHERE type = 'HohesCOrange' AND pk NOT IN "
      "(SELECT pk FROM placements WHERE type = 'HohesCOrange' LIMIT 5)");
  try {
    learn(*s, {});
    FAIL("learn removed models without replace");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::Conflict);
    CHECK_THAT(e.what(), Catch::Contains("would remove 2 models") &&
                             Catch::Contains("HohesCOrange destination (5 usable)") &&
                             Catch::Contains("HohesCOrange storage (5 usable)") &&
                             Catch::Contains("--replace"));
  }
  CHECK(load_model(*s, kThesisKey, "HohesCOrange", Role::Destination));
  LearnOptions replace;
  replace.replace = true;
  LearnReport fifth = learn(*s, replace);
  CHECK(fifth.removed == 2);
  REQUIRE(fifth.removed_models.size() == 2);
  CHECK(fifth.removed_models[0].type == "HohesCOrange");
  CHECK(fifth.removed_models[0].n == 5);
  CHECK(fifth.refit == 0);
  CHECK(!load_model(*s, kThesisKey, "HohesCOrange", Role::Destination));
  CHECK(load_relations(*s, kThesisKey, "BowlLarge", "HohesCOrange").empty());

  // Changed options refit everything they affect.
  LearnOptions bic;
  bic.criterion = Criterion::Bic;
  LearnReport sixth = learn(*s, bic);
  CHECK(sixth.refit == 10);  // the destination models; storage k is fixed at 1
  CHECK(sixth.reused == 10);
}

TEST_CASE("learn: synthetic seats, surface frame, bad options") {
  test::TempDir dir("learn");
  auto s = db::Store::open(dir.file("s.db"));
  // Three seats of cups, 15 each, yaw near pi at every seat (straddling +-pi).
  auto ins = s.prepare(
      "INSERT INTO placements(source, kitchen, human, context, table_name, type, from_location, "
      "from_x, from_y, from_yaw, to_location, to_x, to_y, to_yaw, to_sx, to_sy, to_syaw, "
      "complete) VALUES ('t','K','H','C','T','Cup','Drawer',0,0,0,'Table',?,?,?,?,?,?,1)");
  std::mt19937_64 rng(1);
  std::normal_distribution<double> nd(0, 0.03), ny(0, 0.05);
  const double seats[3][2] = {{1, 1}, {2, 1}, {1.5, 2}};
  for (const auto& seat : seats)
    for (int i = 0; i < 15; ++i) {
      double x = seat[0] + nd(rng), y = seat[1] + nd(rng),
             yaw = std::remainder(M_PI + ny(rng), 2 * M_PI);
      ins.bind_all(x, y, yaw, x - 1, y - 1, yaw).run();
      ins.reset();
    }
  LearnReport r = learn(s, {});
  REQUIRE(r.models.size() == 2);
  auto m = load_model(s, Key{"K", "H", "C", "T"}, "Cup", Role::Destination);
  REQUIRE(m);
  REQUIRE(m->components.size() == 3);
  for (const auto& c : m->components) {
    CHECK(c.n == 15);
    CHECK(c.weight == Approx(1.0 / 3));
    CHECK(std::abs(std::remainder(c.yaw_mu - M_PI, 2 * M_PI)) < 0.05);
    CHECK(c.yaw_kappa > 100);
  }
  CHECK(m->components[0].mean.x() < m->components[2].mean.x());  // ordered by mean x
  LearnOptions surf;
  surf.frame = "surface";
  LearnReport rs = learn(s, surf);
  auto ms = load_model(s, Key{"K", "H", "C", "T"}, "Cup", Role::Destination);
  REQUIRE(ms);
  CHECK(ms->frame == "surface");
  CHECK(ms->surface == std::optional<std::string>("Table"));
  REQUIRE(ms->components.size() == 3);
  CHECK(ms->components[0].mean.x() == Approx(m->components[0].mean.x() - 1).margin(1e-9));
  // Storage needs no table frame: the storage model stays in the map frame, unchanged.
  auto st = load_model(s, Key{"K", "H", "C", "T"}, "Cup", Role::Storage);
  REQUIRE(st);
  CHECK(st->frame == "map");
  CHECK(rs.refit == 1);
  CHECK(rs.reused == 1);
  CHECK(rs.removed == 0);

  LearnOptions bad;
  bad.frame = "world";
  CHECK_THROWS_AS(learn(s, bad), Error);
  bad = {};
  bad.max_components = 0;
  CHECK_THROWS_AS(learn(s, bad), Error);
}

// Another kitchen's names: the thesis CSV with its VR types renamed to names that no
// table of placekb knows (Bowl, Spoon, Mug, ...) must teach the same seats, since the
// placement classes come from the words of the names. The expectation is the original
// names' own arrangement, fitted on the same rows.
TEST_CASE("renamed types teach the same seats as the thesis names") {
  auto csv = test::shared_file("thesis_placements.csv");
  if (!csv) {
    WARN("SKIPPED: ../shared/data/thesis_placements.csv is absent");
    return;
  }
  test::TempDir dir("learn");
  std::ifstream in(*csv);
  std::stringstream text;
  text << in.rdbuf();
  std::string renamed = text.str();
  for (const auto& [from, to] :
       std::vector<std::pair<std::string, std::string>>{{"BowlLarge", "Bowl"},
                                                        {"SpoonSoup", "Spoon"},
                                                        {"SpoonDessert", "DessertSpoon"},
                                                        {"KnifeTable", "Knife"},
                                                        {"ForkTable", "Fork"},
                                                        {"PlateClassic28", "DinnerPlate"},
                                                        {"GlassRound", "Glass"},
                                                        {"GlassTall", "TallGlass"},
                                                        {"Cup", "Mug"}})
    renamed = std::regex_replace(renamed, std::regex("\\b" + from + "\\b"), to);
  const std::string other = dir.file("other_kitchen.csv");
  std::ofstream(other) << renamed;

  auto a = db::Store::open(dir.file("a.db"));
  auto b = db::Store::open(dir.file("b.db"));
  reasoner::import_csv(a, csv->string());
  reasoner::import_csv(b, other);
  learn(a);
  learn(b);
  const auto sa = load_arrangement(a, kThesisKey), sb = load_arrangement(b, kThesisKey);
  REQUIRE(sa);
  REQUIRE(sb);
  REQUIRE(sa->seats.size() == sb->seats.size());
  for (size_t i = 0; i < sa->seats.size(); ++i) {
    CHECK(sb->seats[i].x == Approx(sa->seats[i].x).margin(1e-9));
    CHECK(sb->seats[i].y == Approx(sa->seats[i].y).margin(1e-9));
    CHECK(sb->seats[i].facing == Approx(sa->seats[i].facing).margin(1e-9));
  }
  CHECK(sb->model("Spoon"));
  CHECK(sb->model("Mug"));
  // The CRAM names reach the renamed types without an alias.
  ArrangementEngine ea(a), eb(b);
  CHECK(eb.resolve(*eb.arrangement(kThesisKey), "spoon") == "Spoon");
  CHECK(eb.resolve(*eb.arrangement(kThesisKey), "bowl") == "Bowl");
  CHECK(ea.resolve(*ea.arrangement(kThesisKey), "spoon") == "SpoonSoup");
}
