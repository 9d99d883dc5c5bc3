// learner/select: the component count of mixtures with a known number of blobs.
#include "learner/select.h"

#include "base/error.h"
#include "tests/sklearn_ref.h"

using namespace placekb;
using namespace placekb::learner;

namespace {
const std::vector<Eigen::Vector2d> kCentres = {{0, 0}, {6, 0}, {0, 6}, {6, 6}, {12, 3}, {3, 12}};
}

TEST_CASE("silhouette and BIC recover k = 2..6 of separated blobs") {
  for (int k = 2; k <= 6; ++k) {
    std::vector<Eigen::Vector2d> c(kCentres.begin(), kCentres.begin() + k);
    Points X = test::blobs(c, 60, 0.7, 100 + static_cast<uint64_t>(k));
    SelectOptions s;
    Selection sil = select_components(X, s);
    s.criterion = Criterion::Bic;
    Selection b = select_components(X, s);
    INFO("true k = " << k);
    CHECK(sil.k == k);
    CHECK(b.k == k);
    CHECK(sil.candidates.size() == 8);  // k = 2..9
    CHECK(b.candidates.size() == 9);    // k = 1..9
    REQUIRE(sil.silhouette);
    CHECK(*sil.silhouette > 0.6);
    CHECK(b.fit->mixture.k() == k);
  }
}

TEST_CASE("BIC picks one component for a single blob; silhouette cannot") {
  Points X = test::blobs({{1, 1}}, 200, 0.5, 77);
  SelectOptions s;
  s.criterion = Criterion::Bic;
  CHECK(select_components(X, s).k == 1);
  s.criterion = Criterion::Silhouette;
  CHECK(select_components(X, s).k >= 2);  // silhouette's range starts at 2
}

TEST_CASE("scikit-learn chooses the same k on the same data") {
  test::TempDir dir("select");
  std::vector<Eigen::Vector2d> c(kCentres.begin(), kCentres.begin() + 5);
  Points X = test::blobs(c, 50, 0.9, 5);
  test::write_points(dir.file("X.txt"), X);
  for (auto crit : {Criterion::Silhouette, Criterion::Bic}) {
    SelectOptions s;
    s.criterion = crit;
    auto ref =
        test::sklearn_ref(fmt::format("select {} {} 9 0", dir.file("X.txt"), criterion_name(crit)));
    REQUIRE(ref.size() == 1);
    CHECK(select_components(X, s).k == static_cast<int>(ref[0]));
  }
}

TEST_CASE("silhouette range is 2..min(max, n-1); tiny inputs fall back to k = 1") {
  Points X(4, 2);
  X << 0, 0, 0, 1, 5, 5, 5, 6;
  SelectOptions s;
  Selection sel = select_components(X, s);
  CHECK(sel.candidates.size() == 2);  // k = 2, 3
  CHECK(sel.k == 2);
  Points Y(2, 2);
  Y << 0, 0, 1, 1;
  CHECK(select_components(Y, s).k == 1);
  CHECK(parse_criterion("bic") == Criterion::Bic);
  CHECK_THROWS_AS(parse_criterion("aic"), Error);
}
