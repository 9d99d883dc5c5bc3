// learner/grid: extent, CRAM's row order, scaling, and cell values against the 2-D
// normal density computed here by hand.
#include "learner/grid.h"

#include <cmath>

#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::learner;

namespace {

Component comp(int index, double w, double x, double y, double xx, double xy, double yy) {
  Component c;
  c.index = index;
  c.weight = w;
  c.mean = {x, y};
  c.cov << xx, xy, xy, yy;
  return c;
}

// N(p; m, S) written out: exp(-q/2) / (2 pi sqrt(det S)), q = d^T S^-1 d with the 2x2
// inverse by hand.
double pdf(double px, double py, const Component& c) {
  const double a = c.cov(0, 0), b = c.cov(0, 1), d = c.cov(1, 1);
  const double det = a * d - b * b;
  const double dx = px - c.mean.x(), dy = py - c.mean.y();
  const double q = (d * dx * dx - 2 * b * dx * dy + a * dy * dy) / det;
  return std::exp(-q / 2) / (2 * 3.14159265358979323846 * std::sqrt(det));
}

Costmap two_components() {
  Costmap cm;
  cm.type = "SpoonSoup";
  // A tilted one low in y and a round one high in y, so rows must run bottom-up. Peak
  // densities: 0.8 / (2 pi sqrt(0.004 * 0.002 - 0.0015^2)) = 53.1 low, 0.2 / (2 pi 0.001)
  // = 31.8 high.
  cm.components = {comp(0, 0.8, -0.9, 1.0, 0.004, 0.0015, 0.002),
                   comp(3, 0.2, -0.8, 2.2, 0.001, 0, 0.001)};
  return cm;
}

}  // namespace

TEST_CASE("the grid spans the union of the 3-sigma boxes, origin at cell (0,0)'s corner") {
  auto cm = two_components();
  auto g = make_grid(cm, 0.01);
  const double xmin = std::min(-0.9 - 3 * std::sqrt(0.004), -0.8 - 3 * std::sqrt(0.001));
  const double xmax = std::max(-0.9 + 3 * std::sqrt(0.004), -0.8 + 3 * std::sqrt(0.001));
  const double ymin = 1.0 - 3 * std::sqrt(0.002), ymax = 2.2 + 3 * std::sqrt(0.001);
  CHECK(g.origin_x == Approx(xmin));
  CHECK(g.origin_y == Approx(ymin));
  CHECK(g.cols == static_cast<int>(std::ceil((xmax - xmin) / 0.01)));
  CHECK(g.rows == static_cast<int>(std::ceil((ymax - ymin) / 0.01)));
  CHECK(g.values.size() == static_cast<size_t>(g.cols) * g.rows);
  auto coarse = make_grid(cm, 0.05);
  CHECK(coarse.cols == static_cast<int>(std::ceil((xmax - xmin) / 0.05)));
  CHECK(coarse.resolution == 0.05);
}

TEST_CASE("row 0 is the lowest y, the maximum is 1, cells equal the analytic density ratio") {
  auto cm = two_components();
  auto g = make_grid(cm, 0.01);
  // The maximum cell is exactly 1 and sits near the heavy, low component.
  double mx = 0;
  int mr = -1, mc = -1;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      if (g.at(r, c) > mx) {
        mx = g.at(r, c);
        mr = r;
        mc = c;
      }
  CHECK(mx == 1.0);
  const double cy = g.origin_y + (mr + 0.5) * 0.01;
  CHECK(std::abs(cy - 1.0) < 0.02);
  CHECK(std::abs(g.origin_x + (mc + 0.5) * 0.01 - (-0.9)) < 0.02);
  // The high component (y = 2.2) shows up in the top rows, not the bottom ones.
  const int top = static_cast<int>((2.2 - g.origin_y) / 0.01);
  const int col = static_cast<int>((-0.8 - g.origin_x) / 0.01);
  CHECK(std::abs(g.centre(top, col).y() - 2.2) < 0.01);
  CHECK(g.at(top, col) > 0.5);  // ~31.8 / 53.1
  CHECK(g.at(0, col) < 0.05);   // row 0 is 3 sigma below the low component
  CHECK(g.at(g.rows - 1, mc) < 0.05);

  // Every cell against the hand-computed mixture at its centre.
  auto mixture = [&](double x, double y) {
    return 0.8 * pdf(x, y, cm.components[0]) + 0.2 * pdf(x, y, cm.components[1]);
  };
  double peak = 0;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      peak = std::max(peak, mixture(g.origin_x + (c + 0.5) * 0.01, g.origin_y + (r + 0.5) * 0.01));
  double worst = 0;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const double want =
          mixture(g.origin_x + (c + 0.5) * 0.01, g.origin_y + (r + 0.5) * 0.01) / peak;
      worst = std::max(worst, std::abs(g.at(r, c) - want));
    }
  CHECK(worst < 1e-12);
  CHECK(g.peak == Approx(peak).epsilon(1e-12));
}

TEST_CASE("the grid is clipped to the surface's extent where known") {
  auto cm = two_components();
  cm.surface_box = Box{-1.32, 0.565, -0.515, 3.02};
  cm.components[0].mean = {-1.3, 0.6};  // its 3-sigma box leaves the table
  auto g = make_grid(cm, 0.01);
  CHECK(g.origin_x == Approx(-1.32));
  CHECK(g.origin_y == Approx(0.565));
  CHECK(g.origin_x + g.cols * 0.01 >= -0.8 + 3 * std::sqrt(0.001) - 1e-9);
  CHECK(g.origin_y + g.rows * 0.01 == Approx(2.2 + 3 * std::sqrt(0.001)).margin(0.01));
  // A costmap entirely off the surface is left unclipped instead of emptied.
  Costmap off;
  off.components = {comp(0, 1, 5, 5, 0.001, 0, 0.001)};
  off.surface_box = cm.surface_box;
  auto go = make_grid(off, 0.01);
  CHECK(go.origin_x == Approx(5 - 3 * std::sqrt(0.001)));
  CHECK(go.cols > 0);
}

TEST_CASE("an empty costmap has an empty grid; bad resolutions are rejected") {
  Costmap empty;
  auto g = make_grid(empty);
  CHECK(g.cols == 0);
  CHECK(g.rows == 0);
  CHECK(costmap_value(empty, 0, 0) == 0);
  auto cm = two_components();
  CHECK_THROWS_AS(make_grid(cm, 0), Error);
  CHECK_THROWS_AS(make_grid(cm, -1), Error);
  CHECK_THROWS_AS(make_grid(cm, 1e-6), Error);  // billions of cells
}

TEST_CASE("costmap_value: the density ratio with the grid's scale, or the mixture's mode") {
  auto cm = two_components();
  auto g = make_grid(cm, 0.01);
  auto mixture = [&](double x, double y) {
    return 0.8 * pdf(x, y, cm.components[0]) + 0.2 * pdf(x, y, cm.components[1]);
  };
  // At a cell centre the value is that cell's.
  const int r = 20, c = 7;
  const auto p = g.centre(r, c);
  CHECK(costmap_value(cm, g, p.x(), p.y()) == Approx(g.at(r, c)).epsilon(1e-12));
  CHECK(costmap_value(cm, g, -0.85, 1.7) == Approx(mixture(-0.85, 1.7) / g.peak));
  // Without a grid: scaled by the mode. The components are far apart, so the mode is at
  // the heavy component's mean up to a negligible shift.
  const double mode = 0.8 * pdf(-0.9, 1.0, cm.components[0]);
  CHECK(costmap_value(cm, -0.9, 1.0) == Approx(1.0).epsilon(1e-9));
  CHECK(costmap_value(cm, -0.8, 2.2) == Approx(mixture(-0.8, 2.2) / mode).epsilon(1e-6));
  CHECK(mixture_peak(cm.components) == Approx(mode).epsilon(1e-9));
  // Two overlapping equal components: the mode lies between them, above either mean.
  std::vector<Component> pair{comp(0, 0.5, 0, 0, 0.01, 0, 0.01),
                              comp(1, 0.5, 0.1, 0, 0.01, 0, 0.01)};
  const double mid = 0.5 * pdf(0.05, 0, pair[0]) + 0.5 * pdf(0.05, 0, pair[1]);
  CHECK(mixture_peak(pair) == Approx(mid).epsilon(1e-9));
}

// make_grid_at leaves out the cells where a component's exponent is below -746; there
// the hand-written density underflows to exactly 0 too, so every cell must still match
// it, with tight components far apart over a large grid (most cells left out) and a
// tilted one.
TEST_CASE("tight components over a large grid: every cell equals the hand density") {
  const std::vector<Component> cs = {comp(0, 0.5, 0.3, 0.4, 0.0001, 0, 0.0001),
                                     comp(1, 0.3, 1.6, 1.7, 0.0004, 0.00015, 0.0002),
                                     comp(2, 0.2, 1.0, 0.2, 0.00005, -0.00002, 0.0003)};
  const double res = 0.01;
  const Grid g = make_grid_at(cs, 0.0, 0.0, res, 200, 200);
  std::vector<double> raw(static_cast<size_t>(g.cols) * g.rows);
  double peak = 0;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const double x = (c + 0.5) * res, y = (r + 0.5) * res;
      double v = 0;
      for (const auto& k : cs) v += k.weight * pdf(x, y, k);
      raw[static_cast<size_t>(r) * g.cols + c] = v;
      peak = std::max(peak, v);
    }
  REQUIRE(g.peak == Approx(peak).epsilon(1e-12));
  int zero = 0, mismatched = 0;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const double want = raw[static_cast<size_t>(r) * g.cols + c] / peak;
      const double got = g.at(r, c);
      zero += want == 0;
      if (!(std::abs(got - want) <= 1e-12 * std::max(want, 1e-300))) ++mismatched;
    }
  CHECK(mismatched == 0);
  CHECK(zero > 1000);  // the case does exercise cells that underflow

  // With a negligible fraction, a cell differs from the full sum by less than that
  // fraction of the components' peak densities together (relative to the grid's peak).
  const Grid t = make_grid_at(cs, 0.0, 0.0, res, 200, 200, 1e-12);
  double peaks = 0;
  for (const auto& k : cs) peaks += k.weight * pdf(k.mean.x(), k.mean.y(), k);
  int off = 0, cut = 0;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      const double want = raw[static_cast<size_t>(r) * t.cols + c] / peak;
      off += !(std::abs(t.at(r, c) - want) <= 1e-12 * peaks / peak);
      cut += t.at(r, c) == 0 && want > 0;
    }
  CHECK(off == 0);
  CHECK(cut > 1000);  // and it does leave cells out
}
