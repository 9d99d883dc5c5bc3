// The estimators under the arrangement model: the learner's EM with a covariance floor,
// warm starts, fixed shapes and sample weights (learner/gmm.h), the seat assignment and
// model choice of the pooled relative mixture (learner/relative_mixture.h), seats from
// many episodes (learner/seats.h), and learn's re-check of its inputs under the write
// lock (learner/learn.h). Expected values come from hand algebra, from the mixtures the
// points are drawn from, or from a second way of computing the same thing (a weighted
// fit against the same fit on repeated points), never from the code under test.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <fstream>
#include <random>

#include "base/error.h"
#include "learner/arrangement.h"
#include "learner/gmm.h"
#include "learner/learn.h"
#include "learner/relative_mixture.h"
#include "reasoner/csv.h"
#include "test_support.h"

namespace lr = placekb::learner;
namespace rm = placekb::learner::relmix;
using Eigen::Matrix2d;
using Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

lr::Points draw(const std::vector<Vector2d>& means, const std::vector<double>& sds,
                const std::vector<int>& counts, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  int n = 0;
  for (int c : counts) n += c;
  lr::Points X(n, 2);
  int r = 0;
  for (size_t c = 0; c < means.size(); ++c)
    for (int i = 0; i < counts[c]; ++i, ++r)
      X.row(r) << means[c].x() + sds[c] * nd(rng), means[c].y() + sds[c] * nd(rng);
  return X;
}

Matrix2d rot(double a) {
  Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

}  // namespace

TEST_CASE("covariance floor: eigenvalues below it are raised, the eigenvectors kept") {
  // diag(4e-4, 1e-6) turned by 30 degrees, floor 1e-4: R diag(4e-4, 1e-4) R^T.
  const Matrix2d R = rot(kPi / 6);
  Matrix2d c = R * Vector2d(4e-4, 1e-6).asDiagonal() * R.transpose();
  Matrix2d want = R * Vector2d(4e-4, 1e-4).asDiagonal() * R.transpose();
  CHECK((lr::floor_covariance(c, 1e-4) - want).norm() < 1e-15);
  // Above the floor nothing changes; a multiple of the identity below it becomes the floor.
  CHECK((lr::floor_covariance(want, 1e-5) - want).norm() < 1e-18);
  CHECK((lr::floor_covariance(Matrix2d::Identity() * 1e-8, 1e-4) - Matrix2d::Identity() * 1e-4)
            .norm() < 1e-18);
  // A fit of collinear points: the spread across the line is the floor exactly.
  lr::Points X(20, 2);
  for (int i = 0; i < 20; ++i) X.row(i) << 0.01 * i, 0.01 * i;
  lr::GmmOptions o;
  o.var_floor = 0.02 * 0.02;
  const auto g = lr::fit_gmm(X, 1, o).mixture.components[0];
  Eigen::SelfAdjointEigenSolver<Matrix2d> es(g.cov);
  CHECK(es.eigenvalues()(0) == Approx(0.02 * 0.02).epsilon(1e-9));
}

TEST_CASE("weighted EM equals EM on the points repeated as often as their weights") {
  const lr::Points X = draw({{0, 0}, {1, 0.5}}, {0.2, 0.3}, {40, 30}, 3);
  std::vector<double> w(static_cast<size_t>(X.rows()));
  int total = 0;
  for (size_t i = 0; i < w.size(); ++i) total += static_cast<int>(w[i] = 1 + i % 3);
  lr::Points Y(total, 2);
  int r = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (int k = 0; k < static_cast<int>(w[static_cast<size_t>(i)]); ++k) Y.row(r++) = X.row(i);
  lr::GaussianMixture start;
  start.components = {{0.5, {0.1, 0.1}, Matrix2d::Identity() * 0.1},
                      {0.5, {0.9, 0.4}, Matrix2d::Identity() * 0.1}};
  lr::GmmOptions o;
  o.tol = 1e-10;
  const auto a = lr::fit_gmm(X, start, w, o);
  const auto b = lr::fit_gmm(Y, start, o);
  REQUIRE(a.n_iter == b.n_iter);
  for (size_t c = 0; c < 2; ++c) {
    CHECK((a.mixture.components[c].mean - b.mixture.components[c].mean).norm() < 1e-10);
    CHECK((a.mixture.components[c].cov - b.mixture.components[c].cov).norm() < 1e-10);
    CHECK(a.mixture.components[c].weight == Approx(b.mixture.components[c].weight));
  }
  CHECK(a.mean_log_likelihood == Approx(b.mean_log_likelihood));
  CHECK_THROWS_AS(lr::fit_gmm(X, start, std::vector<double>(w.size(), 0.0), o), placekb::Error);
}

TEST_CASE("a fixed shape fits its weights alone; a converged fit warm-started stays put") {
  // Two components 10 sd apart: each point's responsibility is 1 for its own, so the
  // weights are (count + prior) / (n + 1): (70 + 0.5) / 101 and (30 + 0.5) / 101.
  const lr::Points X = draw({{0, 0}, {1, 0}}, {0.01, 0.01}, {70, 30}, 5);
  lr::GaussianMixture shape;
  shape.components = {{0.5, {0, 0}, Matrix2d::Identity() * 1e-4},
                      {0.5, {1, 0}, Matrix2d::Identity() * 1e-4}};
  lr::GmmOptions o;
  o.weights_only = true;
  const auto f = lr::fit_gmm(X, shape, o).mixture;
  CHECK(f.components[0].weight == Approx(70.5 / 101).epsilon(1e-9));
  CHECK(f.components[1].weight == Approx(30.5 / 101).epsilon(1e-9));
  CHECK(f.components[0].mean == shape.components[0].mean);
  CHECK(f.components[1].cov == shape.components[1].cov);
  // Warm start from a converged fit: converged at the second iteration (the first has no
  // lower bound to compare with) with (almost) the same parameters.
  lr::GmmOptions t;
  t.tol = 1e-12;
  const auto full = lr::fit_gmm(X, 2, t);
  const auto again = lr::fit_gmm(X, full.mixture, lr::GmmOptions{});
  CHECK(again.n_iter == 2);
  CHECK(again.converged);
  CHECK((again.mixture.components[0].mean - full.mixture.components[0].mean).norm() < 1e-9);
  // score_samples is each point's log density.
  const auto ll = lr::score_samples(full.mixture, X);
  for (Eigen::Index i = 0; i < X.rows(); i += 17)
    CHECK(ll[static_cast<size_t>(i)] ==
          Approx(lr::log_density(full.mixture, X.row(i).transpose())).epsilon(1e-12));
}

TEST_CASE("seat assignment: facing seats and a type with two modes") {
  // Two seats facing each other across a table, 0.6 m apart. A cup sits left (a third of
  // the time) or right of the plate, 0.14 m aside and 0.155 m forward; every placement
  // must end at its own seat. (At 0.45 m apart a left cup of one seat would sit exactly
  // where a right cup of the other sits 14 cm further forward: two two-mode explanations
  // of equal likelihood, which positions alone cannot tell apart.)
  const std::vector<rm::Frame> frames{{{0.0, 0.0}, 0.0}, {{0.6, 0.0}, kPi}};
  std::vector<Vector2d> x;
  std::vector<int> truth;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd(0, 0.01);
  for (int i = 0; i < 120; ++i) {
    const int s = i % 2;
    const double side = (i / 2) % 3 == 0 ? -0.14 : 0.14;  // a third on the left
    const lr::Seat seat{frames[s].o.x(), frames[s].o.y(), frames[s].th};
    x.push_back(lr::from_seat_frame(seat, Vector2d(side + nd(rng), 0.155 + nd(rng))));
    truth.push_back(s);
  }
  const rm::Data d = rm::make_data(frames, x, std::vector<std::optional<double>>(x.size()),
                                   std::vector<std::optional<int64_t>>(x.size()));
  int right = 0;
  for (size_t i = 0; i < x.size(); ++i) right += d.seat[i] == truth[i];
  CHECK(right >= 114);  // 95 %
}

TEST_CASE("model choice: k and the floor by held-out likelihood of a known mixture") {
  // One seat (the table frame), two tight modes 0.3 m apart (sd 1 cm, 60 / 40): the
  // simplest candidate within one standard error is k = 2 with a floor no larger than
  // the spread, and the means are the modes.
  const lr::Points X = draw({{0, 0}, {0.3, 0}}, {0.01, 0.01}, {60, 40}, 9);
  std::vector<Vector2d> x;
  for (Eigen::Index i = 0; i < X.rows(); ++i) x.push_back(X.row(i).transpose());
  const std::vector<rm::Frame> table{rm::Frame{}};
  const rm::Data d =
      rm::make_data(table, x, std::vector<std::optional<double>>(x.size()),
                    std::vector<std::optional<int64_t>>(x.size()), std::vector<int>(x.size(), 0));
  double best = 0;
  const rm::Mix m = rm::select(d, {1.0}, 0, 5, nullptr, &best);
  REQUIRE(m.rel.k() == 2);
  CHECK((m.choice == "k=2 floor=0.01" || m.choice == "k=2 floor=0.005"));
  std::vector<Vector2d> means{m.rel.components[0].mean, m.rel.components[1].mean};
  if (means[0].x() > means[1].x()) std::swap(means[0], means[1]);
  CHECK(means[0].norm() < 0.005);
  CHECK((means[1] - Vector2d(0.3, 0)).norm() < 0.005);
  // The held-out mean is near the mixture's own entropy: -H = sum w (log w - log(2 pi e s^2))
  // for well-separated modes (s = 1 cm): about 5.32 nats.
  const double s2 = 1e-4;
  const double h = 0.6 * (std::log(0.6) - std::log(2 * kPi * s2) - 1) +
                   0.4 * (std::log(0.4) - std::log(2 * kPi * s2) - 1);
  CHECK(best == Approx(h).margin(0.3));
}

TEST_CASE("seats from many episodes: settings grouped before the linkage, the seats kept") {
  // 800 episodes, each setting 2 of 3 seats (bowl and spoon): 1600 settings, more than the
  // linkage takes at once; the three seats must still be found where they are.
  const std::vector<lr::Seat> seats{
      {-1.0, 1.0, 0.0, 0, 0}, {-0.6, 1.0, kPi, 0, 0}, {-0.8, 0.6, kPi / 2, 0, 0}};
  std::vector<lr::ArrangementPoint> pts;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> nd(0, 0.01);
  for (int e = 0; e < 800; ++e)
    for (int k = 0; k < 2; ++k) {
      const auto& s = seats[static_cast<size_t>((e + k) % 3)];
      const Vector2d b = lr::from_seat_frame(s, Vector2d(nd(rng), nd(rng)));
      const Vector2d sp = lr::from_seat_frame(s, Vector2d(0.15 + nd(rng), nd(rng)));
      pts.push_back({"BowlLarge", b.x(), b.y(), std::nullopt, e, 1.0});
      pts.push_back({"SpoonSoup", sp.x(), sp.y(), s.facing, e, 2.0});
    }
  const lr::ClassTable classes{{"BowlLarge", "dish"}, {"SpoonSoup", "cutlery"}};
  const placekb::Box box{-1.1, 0.5, -0.5, 1.5};
  const auto a = lr::fit_arrangement(pts, classes, lr::default_footprints(), box);
  REQUIRE(a.seats.size() == 3);
  for (const auto& s : seats) {
    double dmin = 1e9;
    for (const auto& f : a.seats) dmin = std::min(dmin, std::hypot(f.x - s.x, f.y - s.y));
    CHECK(dmin < 0.01);
  }
}

TEST_CASE("learn re-checks its inputs under the write lock and fits again after an import") {
  auto csv = placekb::test::shared_file("thesis_placements.csv");
  if (!csv) {
    WARN("skipped: ../shared/data/thesis_placements.csv is absent");
    return;
  }
  placekb::test::TempDir dir("relearn");
  auto s = placekb::db::Store::open(dir.file("t.db"));
  placekb::reasoner::import_csv(s, csv->string());
  // The CSV again, demonstrated by another person: new rows under another key.
  auto renamed = [&](const std::string& human) {
    std::ifstream in(*csv);
    const auto path = dir.file(human + ".csv");
    std::ofstream out(path);
    for (std::string line; std::getline(in, line);) {
      if (auto at = line.find(",THOMAS,"); at != std::string::npos)
        line.replace(at, 8, "," + human + ",");
      out << line << "\n";
    }
    return path;
  };
  // A second writer lands it during the first fit.
  int calls = 0;
  lr::LearnOptions o;
  o.after_fit = [&] {
    if (calls++ > 0) return;
    auto other = placekb::db::Store::open(dir.file("t.db"));
    placekb::reasoner::import_csv(other, renamed("ANNA"));
  };
  const lr::LearnReport r = lr::learn(s, o);
  CHECK(r.attempts == 2);
  // What was written was fitted on both imports: models for both people.
  int anna = 0, thomas = 0;
  for (const auto& m : r.models) {
    if (m.type != "BowlLarge" || m.role != lr::Role::Destination) continue;
    (m.key.human == "ANNA" ? anna : thomas) += m.n;
  }
  CHECK(anna == 40);
  CHECK(thomas == 40);
  // A writer that lands something new before every write: refused, nothing written.
  auto s2 = placekb::db::Store::open(dir.file("u.db"));
  placekb::reasoner::import_csv(s2, csv->string());
  int n = 0;
  lr::LearnOptions busy;
  busy.after_fit = [&] {
    auto other = placekb::db::Store::open(dir.file("u.db"));
    placekb::reasoner::import_csv(other, renamed(fmt::format("BUSY{}", n++)));
  };
  CHECK_THROWS_AS(lr::learn(s2, busy), placekb::Error);
  auto q = s2.prepare("SELECT count(*) FROM models");
  REQUIRE(q.step());
  CHECK(q.int64(0) == 0);
}
