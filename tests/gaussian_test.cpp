// learner/gaussian: the one planar normal density, against Eigen's Cholesky and the
// density written out by hand.
#include "learner/gaussian.h"

#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

using namespace placekb::learner;

TEST_CASE("the precision factor is Eigen's LLT and triangular solve, to the bit") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1), exponent(-8, 2);
  for (int i = 0; i < 100000; ++i) {
    const double sx = std::pow(10, exponent(rng)), sy = std::pow(10, exponent(rng));
    const double r = 0.999 * unit(rng);
    Eigen::Matrix2d cov;
    cov << sx * sx + 1e-6, r * sx * sy, r * sx * sy, sy * sy + 1e-6;
    const Eigen::LLT<Eigen::Matrix2d> llt(cov);
    REQUIRE(llt.info() == Eigen::Success);
    const Eigen::Matrix2d u = llt.matrixL().solve(Eigen::Matrix2d::Identity()).transpose();
    const auto f = precision_factor(cov);
    REQUIRE(f);
    CHECK(f->u00 == u(0, 0));
    CHECK(f->u01 == u(0, 1));
    CHECK(f->u11 == u(1, 1));
  }
}

TEST_CASE("a covariance that is not positive definite has no density") {
  Eigen::Matrix2d singular, negative, nan;
  singular << 1, 1, 1, 1;
  negative << -1, 0, 0, 1;
  nan << std::numeric_limits<double>::quiet_NaN(), 0, 0, 1;
  for (const auto& cov : {singular, negative, nan}) {
    CHECK_FALSE(precision_factor(cov));
    CHECK_FALSE(log_density_term(Eigen::Vector2d::Zero(), cov));
    CHECK(normal(Gaussian{1, Eigen::Vector2d::Zero(), cov}, Eigen::Vector2d::Zero()) == 0);
  }
}

TEST_CASE("both forms are the normal density written out") {
  Gaussian g{0.3, {1, 2}, Eigen::Matrix2d()};
  g.cov << 0.04, 0.01, 0.01, 0.02;
  const double det = 0.04 * 0.02 - 0.01 * 0.01;
  const Eigen::Vector2d x(1.1, 1.9);
  const Eigen::Vector2d d = x - g.mean;
  const double q = d.dot(g.cov.inverse() * d);
  const double pdf = std::exp(-q / 2) / (2 * std::numbers::pi * std::sqrt(det));
  CHECK(normal(g, x) == Approx(pdf).epsilon(1e-14));
  const auto t = log_density_term(g);
  REQUIRE(t);
  CHECK((*t)(x.x(), x.y()) == Approx(std::log(0.3 * pdf)).epsilon(1e-14));
  CHECK((t->u.precision() - g.cov.inverse()).norm() < 1e-9);
}

TEST_CASE("log_sum_exp is the log of a sum, without overflow") {
  const std::vector<double> a{std::log(1.0), std::log(2.0), std::log(3.0)};
  CHECK(log_sum_exp(a) == Approx(std::log(6.0)));
  const std::vector<double> big{1000, 1000};
  CHECK(log_sum_exp(big) == Approx(1000 + std::log(2.0)));
  CHECK(log_sum_exp({}) == -std::numeric_limits<double>::infinity());
  const std::vector<double> none{-std::numeric_limits<double>::infinity()};
  CHECK(log_sum_exp(none) == -std::numeric_limits<double>::infinity());
}
