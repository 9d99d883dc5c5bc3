// Samples follow the density the costmap describes (SPEC §5), under both models: with
// nothing masked each component's share of 20,000 samples matches its weight (a
// chi-square test at p = 1e-3), spread(F) shrinks the sample covariance by F^2 and the
// yaw's concentration by 1/F^2 without changing the shares, and under a keep-out no sample
// overlaps and the shares follow the weights restricted to the free space (a masked draw
// is rejected as a whole).
//
// The expected shares are the weights (and, under a keep-out, the free mass of each
// component, computed here from the normal's distribution function); the critical values
// come from this file's own incomplete gamma function, checked against a printed table.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "tests/test_support.h"

#include "learner/arrangement.h"
#include "learner/costmap.h"
#include "learner/keepout.h"
#include "learner/learn.h"
#include "learner/sampling.h"
#include "reasoner/csv.h"

using namespace placekb;
using namespace placekb::learner;

namespace {

constexpr int kN = 20000;

// ---- chi-square, independent of the code under test -------------------------------

// Q(a, x) = 1 - P(a, x), the upper regularised incomplete gamma function, by the series
// of P (converges for every x; the x here are below 100).
double upper_gamma_q(double a, double x) {
  if (x <= 0) return 1;
  double term = 1 / a, sum = term;
  for (int n = 1; n < 2000 && term > sum * 1e-17; ++n) {
    term *= x / (a + n);
    sum += term;
  }
  return 1 - std::exp(a * std::log(x) - x - std::lgamma(a)) * sum;
}

// The chi-square critical value for df degrees of freedom at upper tail p, by bisection.
double chi2_critical(int df, double p = 1e-3) {
  double lo = 0, hi = 1000;
  for (int i = 0; i < 200; ++i) {
    const double mid = (lo + hi) / 2;
    (upper_gamma_q(df / 2.0, mid / 2) > p ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

struct Chi2 {
  double stat = 0;
  int df = 0;
  double critical = 0;
};

// Pearson's statistic of observed counts against expected shares (normalised here).
// Cells expected to hold fewer than 5 samples are pooled (with the smallest other cell
// when the pool alone stays below 5), as the approximation asks.
Chi2 chi2(const std::vector<double>& observed, std::vector<double> expected_share) {
  double total = 0, esum = 0;
  for (double o : observed) total += o;
  for (double e : expected_share) esum += e;
  std::vector<std::pair<double, double>> cells;  // (expected count, observed)
  std::pair<double, double> pool{0, 0};
  for (size_t i = 0; i < observed.size(); ++i) {
    const double e = total * expected_share[i] / esum;
    if (e < 5) {
      pool.first += e, pool.second += observed[i];
    } else {
      cells.emplace_back(e, observed[i]);
    }
  }
  if (pool.first > 0 || pool.second > 0) {
    if (pool.first >= 5 || cells.empty()) {
      cells.push_back(pool);
    } else {
      auto small = std::min_element(cells.begin(), cells.end());
      small->first += pool.first, small->second += pool.second;
    }
  }
  Chi2 r;
  for (const auto& [e, o] : cells) r.stat += e > 0 ? (o - e) * (o - e) / e : (o > 0 ? 1e300 : 0);
  r.df = static_cast<int>(cells.size()) - 1;
  r.critical = r.df > 0 ? chi2_critical(r.df) : 0;
  return r;
}

// One cell (df 0) has nothing to test.
#define CHECK_CHI2(expr)                                                        \
  do {                                                                          \
    const Chi2 r_ = (expr);                                                     \
    INFO("chi2 " << r_.stat << " df " << r_.df << " critical " << r_.critical); \
    CHECK((r_.df == 0 || r_.stat < r_.critical));                               \
  } while (0)

Component comp(int index, double w, double x, double y, double sd, double mu = 0,
               double kappa = 0) {
  Component c;
  c.index = index;
  c.weight = w;
  c.mean = {x, y};
  c.cov = Eigen::Matrix2d::Identity() * sd * sd;
  c.yaw_mu = mu;
  c.yaw_kappa = kappa;
  return c;
}

std::vector<double> weights(const std::vector<Component>& cs) {
  std::vector<double> w;
  for (const auto& c : cs) w.push_back(c.weight);
  return w;
}

// The sample covariance of poses.
Eigen::Matrix2d sample_cov(const std::vector<Pose>& ps) {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& p : ps) m += Eigen::Vector2d(p.x, p.y);
  m /= static_cast<double>(ps.size());
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (const auto& p : ps) {
    const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - m;
    c += d * d.transpose();
  }
  return c / static_cast<double>(ps.size() - 1);
}

// Whether the sample covariance S of n draws matches C within 5 standard errors per entry
// (var(S_ij) = (C_ij^2 + C_ii C_jj) / n for a normal).
bool cov_matches(const Eigen::Matrix2d& S, const Eigen::Matrix2d& C, size_t n) {
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const double se = std::sqrt((C(i, j) * C(i, j) + C(i, i) * C(j, j)) / static_cast<double>(n));
      if (std::abs(S(i, j) - C(i, j)) > 5 * se) return false;
    }
  return true;
}

// I1(k) / I0(k), the mean resultant length of a von Mises, by the Bessel series.
double bessel_ratio(double kappa) {
  auto bessel = [](int order, double x) {
    double sum = 0, term = std::pow(x / 2, order) / std::tgamma(order + 1.0);
    for (int k = 0; k < 400; ++k) {
      sum += term;
      term *= (x / 2) * (x / 2) / ((k + 1.0) * (k + 1.0 + order));
    }
    return sum;
  };
  return bessel(1, kappa) / bessel(0, kappa);
}

// Observed counts per component (through the index the sampler reports) and the
// poses drawn from each, for n draws from components with nothing masked.
struct Draws {
  std::vector<double> count;
  std::vector<std::vector<Pose>> poses;
};

Draws draw(const std::vector<Component>& cs, uint64_t seed, double spread, bool keepout_path) {
  Sampler s(seed);
  Draws d;
  d.count.assign(cs.size(), 0);
  d.poses.resize(cs.size());
  for (int i = 0; i < kN; ++i) {
    size_t j = 0;
    Pose p;
    if (keepout_path) {
      auto q = sample_avoiding(cs, {}, {}, s, spread, &j);
      REQUIRE(q);
      p = *q;
    } else {
      p = s.sample(cs, spread, &j);
    }
    REQUIRE(j < cs.size());
    d.count[j] += 1;
    d.poses[j].push_back(p);
  }
  return d;
}

// Every component drawn often enough has its samples centred on its own mean (5 standard
// errors): the reported index is the component the position came from.
void check_positions(const std::vector<Component>& cs, const Draws& d, double spread) {
  for (size_t j = 0; j < cs.size(); ++j) {
    if (d.poses[j].size() < 50) continue;
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (const auto& p : d.poses[j]) m += Eigen::Vector2d(p.x, p.y);
    m /= static_cast<double>(d.poses[j].size());
    const double n = static_cast<double>(d.poses[j].size());
    INFO("component " << j << " n " << n << " sample mean " << m.transpose() << " mean "
                      << cs[j].mean.transpose());
    CHECK(std::abs(m.x() - cs[j].mean.x()) <= 5 * spread * std::sqrt(cs[j].cov(0, 0) / n) + 1e-12);
    CHECK(std::abs(m.y() - cs[j].mean.y()) <= 5 * spread * std::sqrt(cs[j].cov(1, 1) / n) + 1e-12);
  }
}

// The thesis CSV learned with both models, once per test run.
struct Learned {
  db::Store store = db::Store::open(":memory:");
  Key key;
};

Learned* learned() {
  static std::optional<Learned> l;
  static bool tried = false;
  if (!tried) {
    tried = true;
    if (auto csv = test::shared_file("thesis_placements.csv")) {
      l.emplace();
      reasoner::import_csv(l->store, csv->string());
      learn(l->store);
      l->key = resolve_key(l->store, {});
    }
  }
  return l ? &*l : nullptr;
}

const std::vector<std::string> kThesisTypes = {"BaerenMarkeFrischeAlpenmilch38",
                                               "BowlLarge",
                                               "Cup",
                                               "GlassRound",
                                               "HohesCOrange",
                                               "JaNougatBits",
                                               "KnifeTable",
                                               "PlateClassic28",
                                               "SpoonDessert",
                                               "SpoonSoup"};

}  // namespace

TEST_CASE("the chi-square critical values agree with the printed table (p = 1e-3)") {
  // Pearson & Hartley's table, 0.999 quantiles.
  const double table[] = {10.828, 13.816, 16.266, 18.467, 20.515,
                          22.458, 24.322, 26.124, 27.877, 29.588};
  for (int df = 1; df <= 10; ++df) CHECK(chi2_critical(df) == Approx(table[df - 1]).margin(0.002));
  CHECK(chi2_critical(30) == Approx(59.703).margin(0.002));
  // The statistic: a fair split is accepted, a split far off its shares is not.
  CHECK(chi2({5000, 5000}, {0.5, 0.5}).stat == Approx(0));
  const auto off = chi2({1776, 212, 2, 10, 0}, {0.51, 0.30, 0.08, 0.11, 0.002});
  CHECK(off.stat > off.critical);
}

TEST_CASE("a hand-built mixture: shares match the weights, by position, on every path") {
  // Components 1 m apart with 1 cm deviations: a sample's component is read off its x.
  const std::vector<Component> cs{comp(0, 0.45, 0, 0, 0.01), comp(1, 0.25, 1, 0, 0.01),
                                  comp(2, 0.15, 2, 0, 0.01), comp(3, 0.10, 3, 0, 0.01),
                                  comp(4, 0.05, 4, 0, 0.01)};
  const std::vector<double> w{0.45, 0.25, 0.15, 0.10, 0.05};
  for (const double spread : {1.0, 0.5, 0.1}) {
    for (const bool keepout_path : {false, true}) {
      INFO("spread " << spread << (keepout_path ? " sample_avoiding" : " Sampler::sample"));
      const Draws d = draw(cs, 11, spread, keepout_path);
      std::vector<double> by_x(cs.size(), 0);
      for (size_t j = 0; j < cs.size(); ++j)
        for (const auto& p : d.poses[j]) {
          const long k = std::lround(p.x);
          REQUIRE(k == static_cast<long>(j));  // the position came from the reported component
          by_x[static_cast<size_t>(k)] += 1;
        }
      CHECK_CHI2(chi2(by_x, w));
    }
  }
  // The costmap terms' weights need not sum to 1, and a zero weight is never drawn.
  std::vector<Component> unnorm = cs;
  for (auto& c : unnorm) c.weight *= 7;
  unnorm.push_back(comp(5, 0, 5, 0, 0.01));
  const Draws d = draw(unnorm, 12, 1, false);
  CHECK(d.count[5] == 0);
  CHECK_CHI2(chi2({d.count.begin(), d.count.end() - 1}, w));
}

TEST_CASE("spread(F) scales the covariance by F^2 and the yaw's concentration by 1/F^2") {
  Component c = comp(0, 1, -0.9, 1.2, 0.05, 3.05, 8);
  c.cov << 0.004, 0.0018, 0.0018, 0.002;
  for (const double f : {1.0, 0.5, 0.2}) {
    INFO("spread " << f);
    Sampler s(21);
    const auto ps = s.sample({c}, kN, f);
    CHECK(cov_matches(sample_cov(ps), f * f * c.cov, ps.size()));
    // A(kappa / F^2) from the Bessel series; its standard error is below 0.01 here.
    double sc = 0, ss = 0;
    for (const auto& p : ps) sc += std::cos(p.yaw), ss += std::sin(p.yaw);
    CHECK(std::hypot(sc, ss) / kN == Approx(bessel_ratio(c.yaw_kappa / (f * f))).margin(0.01));
    CHECK(std::remainder(std::atan2(ss, sc) - c.yaw_mu, 2 * std::numbers::pi) ==
          Approx(0).margin(0.05));
  }
  Sampler s(1);
  CHECK_THROWS_AS(s.sample({c}, 0.0), Error);
  CHECK_THROWS_AS(s.sample({c}, 1.5), Error);
  CHECK_THROWS_AS(s.sample({c}, std::nan("")), Error);
  CHECK_THROWS_AS(sample_avoiding({c}, {}, {}, s, -1), Error);
}

TEST_CASE("under a keep-out no sample overlaps and the shares follow the free space") {
  using S = Footprint::Shape;
  const Footprint self{S::Circle, 0.002, 0.002};
  // c0 and c2 free, c1 cut in half by a box whose left edge runs through its mean.
  const std::vector<Component> cs{comp(0, 0.5, 0, 0, 0.01), comp(1, 0.3, 1, 0, 0.01),
                                  comp(2, 0.2, 0, 1, 0.01)};
  SECTION("a component fully masked gets no share; the others renormalise") {
    const std::vector<Keepout> ko{{"Plate", 0, 0, std::nullopt, {S::Circle, 0.4, 0.4}}};
    Sampler s(5);
    std::vector<double> n(3, 0);
    for (int i = 0; i < kN; ++i) {
      const auto p = sample_avoiding(cs, self, ko, s);
      REQUIRE(p);
      // circles overlap when their centres are closer than the sum of the radii
      REQUIRE(std::hypot(p->x, p->y) >= (0.4 + 0.002) / 2);
      n[static_cast<size_t>(std::lround(p->x) + 2 * std::lround(p->y))] += 1;  // 0, 1, 2
    }
    CHECK(n[0] == 0);
    CHECK_CHI2(chi2({n[1], n[2]}, {0.3, 0.2}));
  }
  SECTION("a half-masked component keeps the share of its free half") {
    // Box 2 x 2 m centred at (2, 0), yaw 0: x in [1, 3]. The small circle overlaps it when
    // its centre is within 1 mm of the box, i.e. x > 0.999 (|y| is far below 1 m).
    const std::vector<Keepout> ko{{"Tray", 2, 0, 0.0, {S::Box, 2, 2}}};
    const double free1 = 0.5 * std::erfc((1 - 0.999) / 0.01 / std::sqrt(2.0));  // Phi(-0.1)
    Sampler s(6);
    std::vector<double> n(3, 0);
    for (int i = 0; i < kN; ++i) {
      size_t j = 99;
      const auto p = sample_avoiding(cs, self, ko, s, 1.0, &j);
      REQUIRE(p);
      REQUIRE(p->x <= 0.999 + 1e-9);
      const long k = std::lround(p->x) + 2 * std::lround(p->y);
      REQUIRE(k == static_cast<long>(j));
      n[static_cast<size_t>(k)] += 1;
    }
    // Redrawing only the position would have given c1 its full 0.3.
    CHECK_CHI2(chi2(n, {0.5, 0.3 * free1, 0.2}));
  }
  SECTION("no room: nullopt after the bounded tries") {
    const std::vector<Keepout> ko{{"Table", 0.5, 0.5, std::nullopt, {S::Circle, 5, 5}}};
    Sampler s(7);
    CHECK_FALSE(sample_avoiding(cs, self, ko, s));
    CHECK_FALSE(sample_avoiding({}, self, {}, s));
    CHECK_FALSE(sample_avoiding({comp(0, 0, 0, 0, 0.01)}, self, {}, s));
  }
}

TEST_CASE("thesis model on the thesis CSV: 20,000 samples per type follow the weights") {
  Learned* l = learned();
  if (!l) return;
  CostmapEngine e(l->store);
  for (const auto& type : kThesisTypes) {
    const Costmap cm = e.query({type, l->key, Role::Destination, {}, Weights::Learned});
    REQUIRE(!cm.components.empty());
    const auto w = weights(cm.components);
    for (const bool keepout_path : {false, true}) {
      INFO(type << " (" << cm.components.size() << " components)"
                << (keepout_path ? " sample_avoiding" : " Sampler::sample"));
      const Draws d = draw(cm.components, 31, 1.0, keepout_path);
      CHECK_CHI2(chi2(d.count, w));
      check_positions(cm.components, d, 1.0);
    }
  }
}

TEST_CASE("arrangement model on the thesis CSV: 20,000 samples per type follow the weights") {
  Learned* l = learned();
  if (!l) return;
  ArrangementEngine ae(l->store);
  const Arrangement* a = ae.arrangement(l->key);
  REQUIRE(a);
  REQUIRE(a->models.size() >= kThesisTypes.size());
  for (const auto& [type, model] : a->models) {
    const ArrangementCostmap cm = ae.query(l->key, type, {});
    REQUIRE(!cm.components.empty());
    REQUIRE(cm.keepout.empty());  // nothing placed, nothing masked
    const auto w = weights(cm.components);
    INFO(type << " (" << cm.components.size() << " components, rule " << cm.rule << ")");
    const Draws d = draw(cm.components, 41, 1.0, true);
    CHECK_CHI2(chi2(d.count, w));
    check_positions(cm.components, d, 1.0);
    // The same by seat, as the issue counted them: each seat's share is the sum of its
    // components' weights.
    std::map<int, std::pair<double, double>> seat;  // seat -> (weight, count)
    for (size_t j = 0; j < cm.components.size(); ++j) {
      seat[cm.seat_of[j]].first += w[j];
      seat[cm.seat_of[j]].second += d.count[j];
    }
    std::vector<double> sw, sn;
    for (const auto& [s, v] : seat) sw.push_back(v.first), sn.push_back(v.second);
    CHECK_CHI2(chi2(sn, sw));
    // A tighter spread keeps the shares and shrinks each component's covariance by F^2.
    const Draws t = draw(cm.components, 42, 0.5, true);
    CHECK_CHI2(chi2(t.count, w));
    for (size_t j = 0; j < cm.components.size(); ++j)
      if (t.poses[j].size() >= 1000) {
        INFO("component " << j);
        CHECK(cov_matches(sample_cov(t.poses[j]), 0.25 * cm.components[j].cov, t.poses[j].size()));
      }
  }
}
