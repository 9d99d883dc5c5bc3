#include "learner/grid.h"

#include <fmt/format.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace placekb::learner {

Box sigma_box(const std::vector<Component>& components, double sigmas) {
  Box b;
  bool first = true;
  for (const auto& c : components) {
    const double ex = sigmas * std::sqrt(std::max(c.cov(0, 0), 0.0));
    const double ey = sigmas * std::sqrt(std::max(c.cov(1, 1), 0.0));
    Box cb{c.mean.x() - ex, c.mean.y() - ey, c.mean.x() + ex, c.mean.y() + ey};
    if (first) {
      b = cb;
      first = false;
    } else {
      b.xmin = std::min(b.xmin, cb.xmin);
      b.ymin = std::min(b.ymin, cb.ymin);
      b.xmax = std::max(b.xmax, cb.xmax);
      b.ymax = std::max(b.ymax, cb.ymax);
    }
  }
  return b;
}

Box grid_box(const Costmap& cm) {
  Box b = sigma_box(cm.components);
  if (cm.surface_box) {
    Box c{std::max(b.xmin, cm.surface_box->xmin), std::max(b.ymin, cm.surface_box->ymin),
          std::min(b.xmax, cm.surface_box->xmax), std::min(b.ymax, cm.surface_box->ymax)};
    if (!c.empty()) return c;
  }
  return b;
}

namespace {

// One component's density along a grid row, in the fast per-row form: w N = coef *
// exp(-(a dx^2 + 2 b dx dy + c dy^2) / 2) with [[a, b], [b, c]] the precision and coef =
// w det U / (2 pi), both from the component's LogDensityTerm (learner/gaussian.h).
struct RowTerm {
  double mx, my, a, b, c, coef;
};

// The components that have a density; one of weight 0 adds nothing and is left out.
std::vector<RowTerm> prepare(const std::vector<Component>& components) {
  std::vector<RowTerm> out;
  for (const auto& k : components) {
    if (!(k.weight > 0)) continue;
    const auto t = log_density_term(k);
    if (!t) continue;
    const Eigen::Matrix2d p = t->u.precision();
    out.push_back({t->mx, t->my, p(0, 0), p(0, 1), p(1, 1), std::exp(t->offset)});
  }
  return out;
}

int cells_along(double lo, double hi, double res) {
  // A hair of slack so that a box of exactly n cells does not get n + 1 from rounding.
  const double n = std::ceil((hi - lo) / res - 1e-9);
  return std::max(1, static_cast<int>(n));
}

}  // namespace

Grid make_grid(const Costmap& cm, double resolution, double negligible) {
  if (!(resolution > 0) || !std::isfinite(resolution))
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("resolution must be a positive number of metres, not {}", resolution));
  Grid g;
  g.resolution = resolution;
  if (cm.components.empty()) return g;
  const Box b = grid_box(cm);
  const double cols = std::ceil((b.xmax - b.xmin) / resolution);
  const double rows = std::ceil((b.ymax - b.ymin) / resolution);
  if (cols * rows > static_cast<double>(kMaxGridCells))
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("resolution {} gives {:.0f} x {:.0f} cells, more than {}", resolution,
                            cols, rows, kMaxGridCells));
  return make_grid_at(cm.components, b.xmin, b.ymin, resolution,
                      cells_along(b.xmin, b.xmax, resolution),
                      cells_along(b.ymin, b.ymax, resolution), negligible);
}

Grid make_grid_at(const std::vector<Component>& components, double origin_x, double origin_y,
                  double resolution, int cols, int rows, double negligible) {
  if (!(resolution > 0) || !std::isfinite(resolution) || cols < 0 || rows < 0 ||
      static_cast<double>(cols) * rows > static_cast<double>(kMaxGridCells))
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("bad grid geometry: {} x {} cells of {} m", cols, rows, resolution));
  Grid g;
  g.origin_x = origin_x;
  g.origin_y = origin_y;
  g.resolution = resolution;
  g.cols = cols;
  g.rows = rows;
  g.values.assign(static_cast<size_t>(g.cols) * g.rows, 0.0);
  if (g.values.empty()) return g;

  // Row by row: the exponents of one component along a row first (a loop the compiler
  // vectorises, the row's y terms hoisted), then their exponentials. Only the columns
  // where the exponent is above the cut are computed: -746 by default, below which
  // std::exp returns exactly 0, so the cells left out would add exactly 0 (the grid is
  // bit for bit the full sum); ln(negligible) when given.
  const double kTwiceCut = negligible > 0 ? -2 * std::log(negligible) : 2 * 746.0;
  const auto terms = prepare(components);
  std::vector<double> ex(g.cols);
  for (int r = 0; r < g.rows; ++r) {
    double* row = g.values.data() + static_cast<size_t>(r) * g.cols;
    const double y = g.origin_y + (r + 0.5) * resolution;
    for (const auto& p : terms) {
      const double dy = y - p.my;
      const double cy = p.c * dy * dy, by = 2 * p.b * dy;
      // a d^2 + 2 b dy d + c dy^2 < kTwiceCut between the roots in d (a > 0: the
      // precision of a positive definite covariance); no root: the row adds nothing.
      const double disc = p.b * p.b * dy * dy - p.a * (cy - kTwiceCut);
      if (!(disc >= 0)) continue;
      const double root = std::sqrt(disc);
      const double i_lo = (p.mx + (-p.b * dy - root) / p.a - g.origin_x) / resolution - 0.5;
      const double i_hi = (p.mx + (-p.b * dy + root) / p.a - g.origin_x) / resolution - 0.5;
      const int lo = static_cast<int>(std::clamp(std::floor(i_lo) - 1, 0.0, double(g.cols)));
      const int hi = static_cast<int>(std::clamp(std::ceil(i_hi) + 2, 0.0, double(g.cols)));
      for (int i = lo; i < hi; ++i) {
        const double d = g.origin_x + (i + 0.5) * resolution - p.mx;
        ex[i] = -0.5 * ((p.a * d + by) * d + cy);
      }
      for (int i = lo; i < hi; ++i) row[i] += p.coef * std::exp(ex[i]);
    }
  }
  g.peak = *std::max_element(g.values.begin(), g.values.end());
  if (g.peak > 0) {
    const double inv = 1.0 / g.peak;
    // The maximum cell is exactly 1, not 1 +- an ulp.
    for (auto& v : g.values) v = std::min(v * inv, 1.0);
  }
  return g;
}

double costmap_value(const Costmap& cm, const Grid& grid, double x, double y) {
  if (!(grid.peak > 0)) return 0;
  return std::min(1.0, mixture_density(cm.components, {x, y}) / grid.peak);
}

double mixture_peak(const std::vector<Component>& components) {
  // Fixed-point (mean-shift) iteration for a Gaussian mixture's modes:
  // x <- (sum_k r_k Sigma_k^-1)^-1 sum_k r_k Sigma_k^-1 mu_k, r_k = w_k N_k(x).
  double best = 0;
  std::vector<Eigen::Matrix2d> inv;  // the precisions, 0 for a component without a density
  for (const auto& c : components) {
    const auto u = precision_factor(c.cov);
    inv.push_back(u ? u->precision() : Eigen::Matrix2d::Zero());
  }
  for (const auto& start : components) {
    Eigen::Vector2d x = start.mean;
    best = std::max(best, mixture_density(components, x));
    for (int it = 0; it < 200; ++it) {
      Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
      Eigen::Vector2d v = Eigen::Vector2d::Zero();
      for (size_t k = 0; k < components.size(); ++k) {
        const double r = components[k].weight * normal(components[k], x);
        A += r * inv[k];
        v += r * inv[k] * components[k].mean;
      }
      if (!(A.determinant() > 0)) break;
      const Eigen::Vector2d nx = A.inverse() * v;
      const bool done = (nx - x).norm() < 1e-10;
      x = nx;
      best = std::max(best, mixture_density(components, x));
      if (done) break;
    }
  }
  return best;
}

double costmap_value(const Costmap& cm, double x, double y) {
  const double peak = mixture_peak(cm.components);
  if (!(peak > 0)) return 0;
  return std::min(1.0, mixture_density(cm.components, {x, y}) / peak);
}

}  // namespace placekb::learner
