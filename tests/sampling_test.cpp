// learner/sampling: moments of 10k samples per component, the circular mean of yaws,
// component frequencies, and determinism for a seed.
#include "learner/sampling.h"

#include <cmath>
#include <numbers>

#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::learner;

namespace {

Component comp(int index, double w, double x, double y, double xx, double xy, double yy, double mu,
               double kappa) {
  Component c;
  c.index = index;
  c.weight = w;
  c.mean = {x, y};
  c.cov << xx, xy, xy, yy;
  c.yaw_mu = mu;
  c.yaw_kappa = kappa;
  return c;
}

struct Moments {
  double mx = 0, my = 0, xx = 0, xy = 0, yy = 0, yaw_mean = 0, R = 0;
};

Moments moments(const std::vector<Pose>& ps) {
  Moments m;
  const double n = static_cast<double>(ps.size());
  double s = 0, c = 0;
  for (const auto& p : ps) {
    m.mx += p.x / n;
    m.my += p.y / n;
    s += std::sin(p.yaw);
    c += std::cos(p.yaw);
  }
  for (const auto& p : ps) {
    m.xx += (p.x - m.mx) * (p.x - m.mx) / (n - 1);
    m.xy += (p.x - m.mx) * (p.y - m.my) / (n - 1);
    m.yy += (p.y - m.my) * (p.y - m.my) / (n - 1);
  }
  m.yaw_mean = std::atan2(s, c);
  m.R = std::hypot(s, c) / n;
  return m;
}

double angle_diff(double a, double b) {
  return std::remainder(a - b, 2 * std::numbers::pi);
}

}  // namespace

TEST_CASE("10k samples of one component match its mean, covariance and yaw") {
  // Near +-pi on purpose: a linear mean of the yaws would be ~0, the circular one ~pi.
  const auto cases = {comp(0, 1, -0.9, 1.2, 0.004, 0.0018, 0.002, 3.05, 8),
                      comp(1, 1, 0.3, -2, 0.01, -0.004, 0.003, -1.0, 50),
                      comp(2, 1, 0, 0, 0.0001, 0, 0.0009, 0.5, 0.7)};
  for (const auto& c : cases) {
    auto ps = sample_poses({c}, 10000, 42 + c.index);
    REQUIRE(ps.size() == 10000);
    auto m = moments(ps);
    // Standard errors: mean sqrt(var/n); variance var*sqrt(2/n); use 5 of them.
    CHECK(std::abs(m.mx - c.mean.x()) < 5 * std::sqrt(c.cov(0, 0) / 1e4));
    CHECK(std::abs(m.my - c.mean.y()) < 5 * std::sqrt(c.cov(1, 1) / 1e4));
    CHECK(std::abs(m.xx - c.cov(0, 0)) < 5 * c.cov(0, 0) * std::sqrt(2 / 1e4));
    CHECK(std::abs(m.yy - c.cov(1, 1)) < 5 * c.cov(1, 1) * std::sqrt(2 / 1e4));
    CHECK(std::abs(m.xy - c.cov(0, 1)) <
          5 * std::sqrt((c.cov(0, 0) * c.cov(1, 1) + c.cov(0, 1) * c.cov(0, 1)) / 1e4));
    // The circular mean matches mu; the mean resultant length matches A(kappa) =
    // I1(kappa)/I0(kappa), computed here by its series.
    auto bessel = [](int order, double x) {
      double sum = 0, term = std::pow(x / 2, order) / std::tgamma(order + 1.0);
      for (int k = 0; k < 200; ++k) {
        sum += term;
        term *= (x / 2) * (x / 2) / ((k + 1.0) * (k + 1.0 + order));
      }
      return sum;
    };
    const double A = bessel(1, c.yaw_kappa) / bessel(0, c.yaw_kappa);
    CHECK(std::abs(m.R - A) < 0.02);
    CHECK(std::abs(angle_diff(m.yaw_mean, c.yaw_mu)) < 0.05);
    for (const auto& p : ps) {
      CHECK(p.yaw > -std::numbers::pi);
      CHECK(p.yaw <= std::numbers::pi);
    }
  }
}

TEST_CASE("components are picked in proportion to their weights") {
  std::vector<Component> cs{comp(0, 0.2, 0, 0, 1e-6, 0, 1e-6, 0, 10),
                            comp(1, 0.5, 10, 0, 1e-6, 0, 1e-6, 0, 10),
                            comp(2, 0.3, 20, 0, 1e-6, 0, 1e-6, 0, 10)};
  auto ps = sample_poses(cs, 20000, 7);
  int n[3] = {0, 0, 0};
  for (const auto& p : ps) n[static_cast<int>(std::lround(p.x / 10))]++;
  // Binomial standard error sqrt(p(1-p)/n) <= 0.0036; allow 5 of them.
  CHECK(std::abs(n[0] / 20000.0 - 0.2) < 0.018);
  CHECK(std::abs(n[1] / 20000.0 - 0.5) < 0.018);
  CHECK(std::abs(n[2] / 20000.0 - 0.3) < 0.018);
}

TEST_CASE("a seed gives the same poses; another seed gives others") {
  std::vector<Component> cs{comp(0, 0.6, -0.9, 1.2, 0.004, 0.0018, 0.002, 3.05, 8),
                            comp(1, 0.4, -0.7, 2.0, 0.001, 0, 0.002, 0, 2)};
  auto a = sample_poses(cs, 100, 123), b = sample_poses(cs, 100, 123),
       c = sample_poses(cs, 100, 124);
  bool differs = false;
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].x == b[i].x);
    CHECK(a[i].y == b[i].y);
    CHECK(a[i].yaw == b[i].yaw);
    differs = differs || a[i].x != c[i].x;
  }
  CHECK(differs);
  Sampler s(123);
  auto first = s.sample(cs);
  CHECK(first.x == a[0].x);
  CHECK_THROWS_AS(sample_poses({}, 1, 0), Error);
}

TEST_CASE("uniform() stays inside (0, 1); von_mises with kappa 0 is uniform on the circle") {
  Sampler s(1);
  double lo = 1, hi = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = s.uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  CHECK(lo > 0);
  CHECK(hi < 1);
  CHECK(lo < 1e-3);
  CHECK(hi > 1 - 1e-3);
  double sc = 0, ss = 0;
  for (int i = 0; i < 10000; ++i) {
    const double t = s.von_mises(1.0, 0);
    sc += std::cos(t);
    ss += std::sin(t);
  }
  CHECK(std::hypot(sc, ss) / 10000 < 0.04);  // R ~ 1/sqrt(n) for a uniform circle
}
