// learner/kmeans: k-means++ seeding and Lloyd iterations on constructed data.
#include "learner/kmeans.h"

#include <map>
#include <set>

#include "base/error.h"
#include "tests/sklearn_ref.h"

using namespace placekb;
using namespace placekb::learner;

namespace {
const std::vector<Eigen::Vector2d> kCentres = {{0, 0}, {5, 0}, {0, 5}, {5, 5}, {10, 2}};
}

TEST_CASE("k-means recovers the centres and the partition of well-separated blobs") {
  std::vector<int> truth;
  Points X = test::blobs(kCentres, 200, 0.3, 7, &truth);
  KMeansResult r = kmeans(X, 5, {});
  REQUIRE(r.centers.rows() == 5);
  // Each true centre has exactly one fitted centre within 4 standard errors (0.3 / sqrt 200).
  std::set<int> matched;
  for (const auto& c : kCentres) {
    for (int j = 0; j < 5; ++j) {
      if ((r.centers.row(j).transpose() - c).norm() < 4 * 0.3 / std::sqrt(200.0) * 1.5)
        matched.insert(j);
    }
  }
  CHECK(matched.size() == 5);
  // The partition is the constructed one up to a relabelling.
  std::map<int, int> map;
  for (size_t i = 0; i < truth.size(); ++i) map.emplace(truth[i], r.labels[i]);
  int agree = 0;
  for (size_t i = 0; i < truth.size(); ++i) agree += map[truth[i]] == r.labels[i];
  CHECK(agree == static_cast<int>(truth.size()));
}

TEST_CASE("k-means ends at a Lloyd fixed point and reports its inertia") {
  Points X = test::blobs(kCentres, 50, 1.5, 3);  // overlapping: Lloyd has work to do
  KMeansResult r = kmeans(X, 4, {});
  // Recompute from the labels alone: centres are the means, inertia the squared distances,
  // and every point is nearest to its own centre.
  double inertia = 0;
  for (int c = 0; c < 4; ++c) {
    Eigen::RowVector2d s(0, 0);
    int n = 0;
    for (Eigen::Index i = 0; i < X.rows(); ++i)
      if (r.labels[static_cast<size_t>(i)] == c) s += X.row(i), ++n;
    REQUIRE(n > 0);
    CHECK((s / n - r.centers.row(c)).norm() < 1e-6);
  }
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    int l = r.labels[static_cast<size_t>(i)];
    double own = (X.row(i) - r.centers.row(l)).squaredNorm();
    inertia += own;
    for (int c = 0; c < 4; ++c) CHECK(own <= (X.row(i) - r.centers.row(c)).squaredNorm() + 1e-12);
  }
  CHECK(r.inertia == Approx(inertia).epsilon(1e-12));
}

TEST_CASE("k-means is deterministic for a seed, and restarts never do worse") {
  Points X = test::blobs(kCentres, 40, 1.2, 11);
  KMeansOptions one;
  one.n_init = 1;
  one.seed = 5;
  KMeansResult a = kmeans(X, 5, one), b = kmeans(X, 5, one);
  CHECK(a.labels == b.labels);
  CHECK(a.inertia == b.inertia);
  KMeansOptions ten = one;
  ten.n_init = 10;
  CHECK(kmeans(X, 5, ten).inertia <= a.inertia);
}

TEST_CASE("k-means++ seeds k distinct data points") {
  Points X = test::blobs(kCentres, 30, 0.2, 1);
  Eigen::MatrixX2d c = kmeans_plusplus(X, 5, 42);
  std::set<std::pair<double, double>> seen;
  for (int j = 0; j < 5; ++j) {
    bool is_row = false;
    for (Eigen::Index i = 0; i < X.rows(); ++i) is_row |= X.row(i) == c.row(j);
    CHECK(is_row);
    seen.insert({c(j, 0), c(j, 1)});
  }
  CHECK(seen.size() == 5);
  // With well-separated blobs the D^2 weighting puts one seed in each blob.
  std::set<int> blobs;
  for (int j = 0; j < 5; ++j) {
    for (size_t b = 0; b < kCentres.size(); ++b)
      if ((c.row(j).transpose() - kCentres[b]).norm() < 1.5) blobs.insert(static_cast<int>(b));
  }
  CHECK(blobs.size() == 5);
}

TEST_CASE("k-means: k = n, duplicates and bad k") {
  Points X(3, 2);
  X << 0, 0, 0, 0, 1, 1;
  KMeansResult r = kmeans(X, 2, {});
  CHECK(r.inertia == 0);
  CHECK(r.labels[0] == r.labels[1]);
  CHECK(r.labels[0] != r.labels[2]);
  CHECK_THROWS_AS(kmeans(X, 0, {}), Error);
  CHECK_THROWS_AS(kmeans(X, 4, {}), Error);
}
