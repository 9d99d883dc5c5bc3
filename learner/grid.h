// The costmap grid (SPEC §5) and point lookup.
//
// The grid covers the union of the components' 3-sigma boxes (mean ± 3 sqrt(diag cov)),
// intersected with the surface's extent when that is known (a box that misses the
// surface entirely is left unclipped rather than emptied). Cells are squares of side
// `resolution` starting at the box's lower-left corner: `origin` is the corner of cell
// (0, 0), row 0 is the lowest y, values are row-major (CRAM's convention). Each cell
// holds the mixture density (the costmap's renormalised weights) at its centre divided
// by the largest such value, so the maximum is exactly 1.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "learner/costmap.h"

namespace placekb::learner {

inline constexpr double kDefaultResolution = 0.01;  // m
inline constexpr size_t kMaxGridCells = 25'000'000;

struct Grid {
  double origin_x = 0, origin_y = 0, resolution = kDefaultResolution;
  int cols = 0, rows = 0;
  std::vector<double> values;  // rows * cols, values[row * cols + col]
  double peak = 0;             // the raw density that maps to 1 (0 when all cells are 0)

  double at(int row, int col) const { return values[static_cast<size_t>(row) * cols + col]; }
  Eigen::Vector2d centre(int row, int col) const {
    return {origin_x + (col + 0.5) * resolution, origin_y + (row + 0.5) * resolution};
  }
};

// The union of the components' 3-sigma boxes (empty Box for no components).
Box sigma_box(const std::vector<Component>& components, double sigmas = 3);

// The box the grid of `cm` covers: sigma_box clipped to cm.surface_box where known.
Box grid_box(const Costmap& cm);

// The grid of cm at the given resolution. An empty costmap gives a grid of 0 x 0 cells.
// Error(InvalidArgument) for a resolution that is not positive or that would make more
// than kMaxGridCells cells. negligible: a component adds nothing to the cells where its
// density is below this fraction of its own peak; 0 (the default, the thesis model's
// grids): only where exp() underflows to exactly 0, so the grid is the full sum bit for
// bit. The arrangement model's grids, many tight components over the whole table, use
// kArrangementNegligible.
inline constexpr double kArrangementNegligible = 1e-12;
Grid make_grid(const Costmap& cm, double resolution = kDefaultResolution, double negligible = 0.0);

// The grid of the components on a given geometry (cells of side resolution from the
// corner (origin_x, origin_y)), scaled so that its maximum is 1: what make_grid computes
// once it has chosen the box. For callers that hold a grid's geometry but not its values
// (the Prolog costmap_value/4 recovers the scale this way).
Grid make_grid_at(const std::vector<Component>& components, double origin_x, double origin_y,
                  double resolution, int cols, int rows, double negligible = 0.0);

// The grid's value at (x, y): the scaled mixture density, with the same scaling as `grid`
// (density / grid.peak), for planners that validate a pose. Between cell centres the
// density can exceed the best cell's by a hair, so the value is capped at 1.
double costmap_value(const Costmap& cm, const Grid& grid, double x, double y);

// Without a grid the scale is the mixture's maximum (its highest mode, found by
// fixed-point iteration from every component mean): the limit of the grid's scale as the
// resolution goes to 0. 0 for an empty costmap.
double costmap_value(const Costmap& cm, double x, double y);
double mixture_peak(const std::vector<Component>& components);

}  // namespace placekb::learner
