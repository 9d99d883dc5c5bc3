// learner/vonmises: circular fits of yaw samples from known von Mises distributions.
#include "learner/vonmises.h"

#include <fstream>
#include <numbers>

#include "tests/sklearn_ref.h"

using namespace placekb;
using namespace placekb::learner;

namespace {

constexpr double kPi = std::numbers::pi;

double wrap(double a) {
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

// Best & Fisher (1979) rejection sampler, written independently of the code under test.
std::vector<double> best_fisher(double mu, double kappa, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double tau = 1 + std::sqrt(1 + 4 * kappa * kappa);
  double rho = (tau - std::sqrt(2 * tau)) / (2 * kappa);
  double r = (1 + rho * rho) / (2 * rho);
  std::vector<double> out;
  while (static_cast<int>(out.size()) < n) {
    double z = std::cos(kPi * u(rng)), f = (1 + r * z) / (r + z), c = kappa * (r - f);
    double u2 = u(rng);
    if (c * (2 - c) - u2 <= 0 && std::log(c / u2) + 1 - c < 0) continue;
    double s = u(rng) < 0.5 ? -1 : 1;
    out.push_back(wrap(mu + s * std::acos(f)));
  }
  return out;
}

std::vector<double> numpy_vonmises(double mu, double kappa, int n, uint64_t seed) {
  test::TempDir dir("vm");
  test::sklearn_ref(
      fmt::format("vonmises {:.17g} {:.17g} {} {} {}", mu, kappa, n, seed, dir.file("a.txt")));
  std::ifstream f(dir.file("a.txt"));
  std::vector<double> v;
  double x;
  while (f >> x) v.push_back(x);
  REQUIRE(static_cast<int>(v.size()) == n);
  return v;
}

}  // namespace

TEST_CASE("A1 = I1/I0 against tabulated Bessel values, continuous across 500") {
  // I0(1) = 1.2660658777520082, I1(1) = 0.5651591039924851 (Abramowitz & Stegun table 9.8).
  CHECK(bessel_ratio_a1(1.0) == Approx(0.5651591039924851 / 1.2660658777520082).epsilon(1e-13));
  // I0(10) = 2815.716628466254, I1(10) = 2670.988303701255.
  CHECK(bessel_ratio_a1(10.0) == Approx(2670.988303701255 / 2815.716628466254).epsilon(1e-13));
  CHECK(std::abs(bessel_ratio_a1(500 - 1e-9) - bessel_ratio_a1(500 + 1e-9)) < 1e-12);
  CHECK(bessel_ratio_a1(0) == 0);
}

TEST_CASE("Newton refines the Best-Fisher approximation of A1^-1") {
  for (double k : {0.05, 0.4, 1.0, 2.5, 6.0, 30.0, 300.0, 3000.0}) {
    double r = bessel_ratio_a1(k);
    INFO("kappa = " << k);
    CHECK(a1inv(r) == Approx(k).epsilon(1e-9));
    CHECK(std::abs(a1inv(r) - k) <= std::abs(a1inv_approx(r) - k) + 1e-12);
  }
  CHECK(a1inv(0) == 0);
  CHECK(a1inv(1) == kMaxKappa);
}

TEST_CASE("von Mises fit recovers mu and kappa of known distributions") {
  struct Case {
    double mu, kappa;
    std::vector<double> sample;
  };
  std::vector<Case> cases = {
      {0.7, 5.0, best_fisher(0.7, 5.0, 20000, 1)},
      {-2.0, 0.5, best_fisher(-2.0, 0.5, 20000, 2)},
      {1.2, 40.0, numpy_vonmises(1.2, 40.0, 20000, 3)},
      {kPi, 8.0, numpy_vonmises(kPi, 8.0, 20000, 4)},
  };
  for (const auto& c : cases) {
    VonMises v = fit_von_mises(c.sample);
    INFO("mu = " << c.mu << " kappa = " << c.kappa << " fitted " << v.mu << " " << v.kappa);
    // Standard errors at n = 20000: mu ~ 1/sqrt(n kappa A1), kappa ~ a few percent.
    CHECK(std::abs(wrap(v.mu - c.mu)) < 0.05);
    CHECK(v.kappa == Approx(c.kappa).epsilon(0.05));
    CHECK(v.mu > -kPi);
    CHECK(v.mu <= kPi);
    CHECK(v.var == Approx(-2 * std::log(v.r)));
  }
}

TEST_CASE("yaws straddling +-pi are one cluster at pi; a Gaussian on raw angles is not") {
  std::vector<double> yaws = numpy_vonmises(kPi, 20.0, 2000, 9);
  int pos = 0;
  for (double y : yaws) pos += y > 0;
  REQUIRE(pos > 800);  // the data really straddle the cut
  REQUIRE(pos < 1200);
  VonMises v = fit_von_mises(yaws);
  CHECK(std::abs(wrap(v.mu - kPi)) < 0.03);
  CHECK(v.kappa == Approx(20.0).epsilon(0.1));
  CHECK(v.var < 0.07);  // about 1 / kappa
  // The thesis's hack: mean and variance of the raw angles. The mean lands near 0, where
  // no sample lies, and the variance is about pi^2 instead of 1/20.
  double mean = 0, var = 0;
  for (double y : yaws) mean += y;
  mean /= static_cast<double>(yaws.size());
  for (double y : yaws) var += (y - mean) * (y - mean);
  var /= static_cast<double>(yaws.size());
  fmt::print(
      "yaw at pi: von Mises mu {:.4f} kappa {:.2f} var {:.4f}; raw Gaussian mean {:.4f} var "
      "{:.4f}\n",
      v.mu, v.kappa, v.var, mean, var);
  CHECK(std::abs(wrap(mean - kPi)) > 2.5);
  CHECK(var > 8.0);
  int near_raw_mean = 0;
  for (double y : yaws) near_raw_mean += std::abs(wrap(y - mean)) < 1.0;
  CHECK(near_raw_mean == 0);
}

TEST_CASE("von Mises edge cases: hand-computed R, identical angles, -pi, empty") {
  double a = 0.3;
  VonMises v = fit_von_mises(std::vector<double>{a, -a});
  CHECK(v.mu == Approx(0).margin(1e-15));
  CHECK(v.r == Approx(std::cos(a)).epsilon(1e-15));
  CHECK(v.var == Approx(-2 * std::log(std::cos(a))).epsilon(1e-14));
  VonMises same = fit_von_mises(std::vector<double>{-kPi, -kPi, kPi});
  CHECK(same.mu == Approx(kPi));
  CHECK(same.kappa == kMaxKappa);
  CHECK(same.var == Approx(0).margin(1e-12));
  VonMises opposite = fit_von_mises(std::vector<double>{0, kPi});
  CHECK(opposite.kappa == Approx(0).margin(1e-12));
  CHECK(std::isfinite(opposite.var));
  CHECK(fit_von_mises(std::vector<double>{}).n == 0);
}
