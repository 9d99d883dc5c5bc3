// learner/gmm: EM against closed forms and scikit-learn's GaussianMixture.
#include "learner/gmm.h"

#include <Eigen/Dense>

#include <algorithm>
#include <numeric>

#include "base/error.h"
#include "tests/sklearn_ref.h"

using namespace placekb;
using namespace placekb::learner;

namespace {

// Anisotropic blobs: each centre with its own covariance L L^T.
Points anisotropic(const std::vector<Eigen::Vector2d>& centres,
                   const std::vector<Eigen::Matrix2d>& chol, int n_per, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  Points X(static_cast<Eigen::Index>(centres.size()) * n_per, 2);
  Eigen::Index r = 0;
  for (size_t c = 0; c < centres.size(); ++c)
    for (int i = 0; i < n_per; ++i, ++r) {
      Eigen::Vector2d z(nd(rng), nd(rng));
      X.row(r) = (centres[c] + chol[c] * z).transpose();
    }
  return X;
}

// Fitted means matched to reference means: the largest distance under the best
// permutation.
double mean_mismatch(const GaussianMixture& m, const std::vector<Eigen::Vector2d>& ref) {
  std::vector<int> perm(ref.size());
  std::iota(perm.begin(), perm.end(), 0);
  double best = 1e300;
  do {
    double worst = 0;
    for (size_t c = 0; c < ref.size(); ++c)
      worst = std::max(worst, (m.components[c].mean - ref[static_cast<size_t>(perm[c])]).norm());
    best = std::min(best, worst);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

}  // namespace

TEST_CASE("one component is the sample mean and covariance plus reg_covar") {
  Points X = test::blobs({{1, 2}}, 300, 0.5, 4);
  GmmFit f = fit_gmm(X, 1, {});
  Eigen::RowVector2d mean = X.colwise().mean();
  Eigen::MatrixX2d d = X.rowwise() - mean;
  Eigen::Matrix2d cov = d.transpose() * d / static_cast<double>(X.rows());
  cov.diagonal().array() += 1e-6;
  const Gaussian& g = f.mixture.components[0];
  CHECK((g.mean - mean.transpose()).norm() < 1e-12);
  CHECK((g.cov - cov).norm() < 1e-12);
  CHECK(g.weight == Approx(1.0));
  // Closed-form mean log-likelihood of a Gaussian at its ML estimate:
  // -ln(2 pi) - 0.5 ln det(cov) - 0.5 * mean Mahalanobis^2.
  Eigen::Matrix2d P = cov.inverse();  // independent route: explicit inverse
  double maha = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i) maha += d.row(i) * P * d.row(i).transpose();
  double ll = -std::log(2 * M_PI) - 0.5 * std::log(cov.determinant()) -
              0.5 * maha / static_cast<double>(X.rows());
  CHECK(f.mean_log_likelihood == Approx(ll).epsilon(1e-12));
  CHECK(log_density(f.mixture, Eigen::Vector2d(1, 2)) ==
        Approx(-std::log(2 * M_PI) - 0.5 * std::log(cov.determinant()) -
               0.5 * (Eigen::Vector2d(1, 2) - g.mean).dot(P * (Eigen::Vector2d(1, 2) - g.mean))));
}

TEST_CASE("EM matches scikit-learn's GaussianMixture on well-separated mixtures") {
  test::TempDir dir("gmm");
  Eigen::Matrix2d a, b, c, d;
  a << 0.4, 0, 0.3, 0.2;
  b << 0.2, 0, -0.1, 0.6;
  c << 0.5, 0, 0, 0.1;
  d << 0.3, 0, 0.25, 0.3;
  struct Case {
    std::vector<Eigen::Vector2d> centres;
    std::vector<Eigen::Matrix2d> chol;
    int n_per;
  };
  std::vector<Case> cases = {
      {{{0, 0}, {4, 1}}, {a, b}, 300},
      {{{0, 0}, {4, 1}, {1, 5}}, {a, b, c}, 250},
      {{{0, 0}, {4, 1}, {1, 5}, {6, 6}}, {a, b, c, d}, 200},
  };
  uint64_t seed = 10;
  for (const auto& cs : cases) {
    const int k = static_cast<int>(cs.centres.size());
    Points X = anisotropic(cs.centres, cs.chol, cs.n_per, seed++);
    test::write_points(dir.file("X.txt"), X);
    auto ref = test::sklearn_ref(fmt::format("gmm {} {}", dir.file("X.txt"), k));
    REQUIRE(ref.size() == 4 + 2 * static_cast<size_t>(k));
    std::vector<Eigen::Vector2d> ref_means;
    for (int j = 0; j < k; ++j) ref_means.emplace_back(ref[4 + 2 * j], ref[5 + 2 * j]);
    GmmFit f = fit_gmm(X, k, {});
    INFO("k = " << k);
    fmt::print("gmm k={}: mean ll ours {:.6f} sklearn {:.6f}; iterations ours {} sklearn {}\n", k,
               f.mean_log_likelihood, ref[0], f.n_iter, ref[2]);
    CHECK(std::abs(f.mean_log_likelihood - ref[0]) < 1e-3);
    CHECK(mean_mismatch(f.mixture, ref_means) < 1e-2);
    CHECK(std::abs(bic(f.mean_log_likelihood, static_cast<size_t>(X.rows()), k) - ref[3]) <
          2e-3 * static_cast<double>(X.rows()));
    double wsum = 0;
    for (const auto& g : f.mixture.components) wsum += g.weight;
    CHECK(wsum == Approx(1.0).epsilon(1e-12));
    CHECK(f.converged);
  }
}

TEST_CASE("labels are the maximum posterior and predict agrees with the fit") {
  Points X = test::blobs({{0, 0}, {5, 5}}, 100, 0.5, 8);
  GmmFit f = fit_gmm(X, 2, {});
  CHECK(predict(f.mixture, X) == f.labels);
  CHECK(mean_log_likelihood(f.mixture, X) == Approx(f.mean_log_likelihood).epsilon(1e-14));
  CHECK(f.labels[0] != f.labels[150]);
}

TEST_CASE("BIC counts k*(2+3) + k-1 parameters") {
  CHECK(gmm_parameter_count(1) == 5);
  CHECK(gmm_parameter_count(4) == 23);
  CHECK(bic(-1.5, 100, 2) == Approx(-2 * 100 * -1.5 + 11 * std::log(100.0)));
}

TEST_CASE("GMM rejects bad k and bad initial labels") {
  Points X = test::blobs({{0, 0}}, 5, 1.0, 1);
  CHECK_THROWS_AS(fit_gmm(X, 0, {}), Error);
  CHECK_THROWS_AS(fit_gmm(X, 6, {}), Error);
  CHECK_THROWS_AS(fit_gmm(X, std::vector<int>{0, 1, 2, 0, 9}, 3, {}), Error);
  CHECK_THROWS_AS(fit_gmm(X, std::vector<int>{0, 1}, 2, {}), Error);
}
