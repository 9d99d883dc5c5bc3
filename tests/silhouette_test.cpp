// learner/silhouette: against a hand calculation and scikit-learn's silhouette_score.
#include "learner/silhouette.h"

#include "base/error.h"
#include "learner/kmeans.h"
#include "tests/sklearn_ref.h"

using namespace placekb;
using namespace placekb::learner;

TEST_CASE("silhouette of four points by hand") {
  Points X(4, 2);
  X << 0, 0, 0, 1, 4, 0, 4, 1;
  std::vector<int> labels = {0, 0, 1, 1};
  // Every point: a = 1, b = (4 + sqrt(17)) / 2; by symmetry all four are equal.
  double b = (4 + std::sqrt(17.0)) / 2, s = (b - 1) / b;
  CHECK(silhouette_score(X, labels) == Approx(s).epsilon(1e-15));
}

TEST_CASE("a point alone in its cluster scores 0, and bad label sets throw") {
  Points X(3, 2);
  X << 0, 0, 0, 2, 10, 0;
  std::vector<int> labels = {0, 0, 1};
  // Points 0 and 1: a = 2, b = 10 resp. sqrt(104); point 2 scores 0.
  double s0 = (10.0 - 2) / 10, s1 = (std::sqrt(104.0) - 2) / std::sqrt(104.0);
  CHECK(silhouette_score(X, labels) == Approx((s0 + s1) / 3).epsilon(1e-15));
  CHECK_THROWS_AS(silhouette_score(X, std::vector<int>{0, 0, 0}), Error);
  CHECK_THROWS_AS(silhouette_score(X, std::vector<int>{0, 1, 2}), Error);
  CHECK_THROWS_AS(silhouette_score(X, std::vector<int>{0, 1}), Error);
}

TEST_CASE("silhouette equals scikit-learn's silhouette_score within 1e-9") {
  test::TempDir dir("silhouette");
  struct Case {
    const char* name;
    Points X;
    std::vector<int> labels;
  };
  std::vector<Case> cases;
  {  // k-means labels of blobs (the way model selection uses it)
    Points X = test::blobs({{0, 0}, {3, 0}, {0, 3}, {3, 3}}, 400, 0.8, 5);
    cases.push_back({"kmeans k=4", X, kmeans(X, 4, {}).labels});
  }
  {  // arbitrary labels, including a singleton and unequal sizes (n = 2503 exercises tails)
    Points X = test::blobs({{0, 0}, {1, 1}}, 1251, 1.0, 9);
    Points Y(X.rows() + 1, 2);
    Y << X, Eigen::RowVector2d(7, 7);
    std::vector<int> labels(static_cast<size_t>(Y.rows()));
    std::mt19937_64 rng(3);
    for (auto& l : labels) l = static_cast<int>(rng() % 3);
    labels.back() = 3;
    cases.push_back({"random labels + singleton", Y, labels});
  }
  for (const auto& c : cases) {
    INFO(c.name);
    test::write_points(dir.file("X.txt"), c.X);
    test::write_ints(dir.file("l.txt"), c.labels);
    auto ref =
        test::sklearn_ref(fmt::format("silhouette {} {}", dir.file("X.txt"), dir.file("l.txt")));
    REQUIRE(ref.size() == 1);
    double ours = silhouette_score(c.X, c.labels);
    fmt::print("silhouette {}: ours {:.15f} sklearn {:.15f}\n", c.name, ours, ref[0]);
    CHECK(std::abs(ours - ref[0]) < 1e-9);
  }
}

TEST_CASE("silhouette subsampling scores a subset") {
  Points X = test::blobs({{0, 0}, {4, 0}}, 1000, 1.0, 2);
  std::vector<int> labels = kmeans(X, 2, {}).labels;
  double full = silhouette_score(X, labels);
  SilhouetteOptions all;
  all.sample_size = 5000;  // more than n: every point
  CHECK(silhouette_score(X, labels, all) == full);
  SilhouetteOptions some;
  some.sample_size = 600;
  some.seed = 1;
  double sub = silhouette_score(X, labels, some);
  CHECK(sub != full);
  CHECK(std::abs(sub - full) < 0.05);  // a random 30% subset estimates the mean
}
