// The shared drawing of learner/render_cairo.h.
#include "learner/render_cairo.h"

#include "base/output_file.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>

namespace placekb::learner::picture {

namespace {

// Component outline colours (Tableau 10).
constexpr std::array<Rgb, 10> kPalette{{{0.12, 0.47, 0.71},
                                        {1.00, 0.50, 0.05},
                                        {0.17, 0.63, 0.17},
                                        {0.84, 0.15, 0.16},
                                        {0.58, 0.40, 0.74},
                                        {0.55, 0.34, 0.29},
                                        {0.89, 0.47, 0.76},
                                        {0.50, 0.50, 0.50},
                                        {0.74, 0.74, 0.13},
                                        {0.09, 0.75, 0.81}}};

}  // namespace

// Past the base palette, hues step by the golden angle and lightness alternates, so that
// no two indices share a colour however many types or components there are.
Rgb palette(int i) {
  if (i < 0) i = 0;
  if (static_cast<size_t>(i) < kPalette.size()) return kPalette[static_cast<size_t>(i)];
  const int j = i - static_cast<int>(kPalette.size());
  const double h = std::fmod(0.07 + j * 0.381966, 1.0) * 6;  // sextant of the hue circle
  const double v = j % 2 ? 0.55 : 0.80, sat = j % 3 == 2 ? 0.55 : 0.85;
  const double c = v * sat, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  const int sx = static_cast<int>(h);
  const Rgb rgb = sx == 0   ? Rgb{c, x, 0}
                  : sx == 1 ? Rgb{x, c, 0}
                  : sx == 2 ? Rgb{0, c, x}
                  : sx == 3 ? Rgb{0, x, c}
                  : sx == 4 ? Rgb{x, 0, c}
                            : Rgb{c, 0, x};
  return {rgb.r + m, rgb.g + m, rgb.b + m};
}

Layout layout(const PlacementAnswer& cm, const Grid& grid, const RenderOptions& o) {
  Box w;
  bool any = false;
  auto add = [&](const Box& b) {
    if (!any) {
      w = b;
      any = true;
      return;
    }
    w.xmin = std::min(w.xmin, b.xmin);
    w.ymin = std::min(w.ymin, b.ymin);
    w.xmax = std::max(w.xmax, b.xmax);
    w.ymax = std::max(w.ymax, b.ymax);
  };
  if (grid.cols > 0)
    add({grid.origin_x, grid.origin_y, grid.origin_x + grid.cols * grid.resolution,
         grid.origin_y + grid.rows * grid.resolution});
  if (!cm.components.empty()) add(sigma_box(cm.components, 3));
  if (cm.surface_box) add(*cm.surface_box);
  for (const auto& p : cm.placed) add({p.x - 0.05, p.y - 0.05, p.x + 0.05, p.y + 0.05});
  for (const auto& k : cm.keepout) {
    const double r = 0.5 * std::hypot(k.footprint.length, k.footprint.width);
    add({k.x - r, k.y - r, k.x + r, k.y + r});
  }
  if (!any) w = {-0.5, -0.5, 0.5, 0.5};
  const double pad = 0.05;
  w = {w.xmin - pad, w.ymin - pad, w.xmax + pad, w.ymax + pad};
  Layout l;
  l.world = w;
  l.s = o.pixels_per_metre > 0 ? o.pixels_per_metre : 320;
  // Keep pictures of a sane size whatever the extent: 200..1400 px for the map.
  const double longest = std::max(w.xmax - w.xmin, w.ymax - w.ymin);
  l.s = std::clamp(l.s, 200 / longest, 1400 / longest);
  l.map_w = (w.xmax - w.xmin) * l.s;
  l.map_h = (w.ymax - w.ymin) * l.s;
  l.width = std::ceil(l.map_w + 2 * kMargin + kLegendW);
  l.height = std::ceil(std::max(l.map_h, kMinMapH) + 2 * kMargin);
  return l;
}

void set(cairo_t* cr, Rgb c, double a) {
  cairo().cairo_set_source_rgba(cr, c.r, c.g, c.b, a);
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size, bool bold) {
  cairo().cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                                 bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo().cairo_set_font_size(cr, size);
  cairo().cairo_move_to(cr, x, y);
  cairo().cairo_show_text(cr, s.c_str());
}

void draw_ellipses(cairo_t* cr, const Layout& l, const Component& c, Rgb colour, bool label) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c.cov);
  const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0);
  const Eigen::Vector2d major = es.eigenvectors().col(1);
  // In device space y points down, so the angle flips sign.
  const double angle = -std::atan2(major.y(), major.x());
  for (int k = 1; k <= 3; ++k) {
    const double a = k * std::sqrt(ev(1)) * l.s, b = k * std::sqrt(ev(0)) * l.s;
    if (!(a > 0) || !(b > 0)) continue;
    cairo().cairo_save(cr);
    cairo().cairo_translate(cr, l.px(c.mean.x()), l.py(c.mean.y()));
    cairo().cairo_rotate(cr, angle);
    cairo().cairo_scale(cr, a, b);
    cairo().cairo_new_path(cr);
    cairo().cairo_arc(cr, 0, 0, 1, 0, 2 * std::numbers::pi);
    cairo().cairo_restore(cr);
    set(cr, colour, k == 1 ? 1.0 : k == 2 ? 0.75 : 0.5);
    cairo().cairo_set_line_width(cr, k == 1 ? 2.0 : 1.2);
    const double dash[] = {5, 3};
    cairo().cairo_set_dash(cr, dash, k == 3 ? 2 : 0, 0);
    cairo().cairo_stroke(cr);
  }
  cairo().cairo_set_dash(cr, nullptr, 0, 0);
  set(cr, colour);
  cairo().cairo_arc(cr, l.px(c.mean.x()), l.py(c.mean.y()), 3, 0, 2 * std::numbers::pi);
  cairo().cairo_fill(cr);
  if (!label) return;
  set(cr, {0, 0, 0});
  text(cr, l.px(c.mean.x()) + 5, l.py(c.mean.y()) - 5, fmt::format("{}", c.index), 12, true);
}

void arrow(cairo_t* cr, double x0, double y0, double yaw, double len) {
  // Device space: y down, so the direction's y flips.
  const double dx = std::cos(yaw), dy = -std::sin(yaw);
  const double x1 = x0 + dx * len, y1 = y0 + dy * len;
  cairo().cairo_move_to(cr, x0, y0);
  cairo().cairo_line_to(cr, x1, y1);
  cairo().cairo_stroke(cr);
  const double h = std::max(4.0, len * 0.35), spread = 0.45;
  for (double side : {spread, -spread}) {
    const double ax = std::cos(std::atan2(dy, dx) + std::numbers::pi + side);
    const double ay = std::sin(std::atan2(dy, dx) + std::numbers::pi + side);
    cairo().cairo_move_to(cr, x1, y1);
    cairo().cairo_line_to(cr, x1 + ax * h, y1 + ay * h);
  }
  cairo().cairo_stroke(cr);
}

void legend_swatch(cairo_t* cr, double lx, double ly, Rgb colour) {
  set(cr, colour);
  cairo().cairo_set_line_width(cr, 2);
  cairo().cairo_new_path(cr);
  cairo().cairo_arc(cr, lx + 7, ly - 4, 6, 0, 2 * std::numbers::pi);
  cairo().cairo_stroke(cr);
}

void draw_map_area(cairo_t* cr, const Layout& l) {
  cairo().cairo_set_source_rgb(cr, 0.97, 0.97, 0.97);
  cairo().cairo_rectangle(cr, kMargin, kMargin, l.map_w, l.map_h);
  cairo().cairo_fill(cr);
}

void draw_outline(cairo_t* cr, const Layout& l, const std::optional<Box>& box) {
  if (!box) return;
  const auto& b = *box;
  cairo().cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
  cairo().cairo_set_line_width(cr, 2.5);
  cairo().cairo_rectangle(cr, l.px(b.xmin), l.py(b.ymax), (b.xmax - b.xmin) * l.s,
                          (b.ymax - b.ymin) * l.s);
  cairo().cairo_stroke(cr);
}

void check(cairo_status_t st, const std::string& path) {
  if (st != CAIRO_STATUS_SUCCESS)
    throw Error(Error::Kind::InvalidInput, fmt::format("{}: cannot write picture: {}", path,
                                                       cairo().cairo_status_to_string(st)));
}

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void save_marked(std::string bytes, const std::string& path, bool svg) {
  bytes = svg ? output::mark_svg(std::move(bytes)) : output::mark_png(std::move(bytes));
  errno = 0;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (out) out.flush();
  if (!out)
    throw Error(Error::Kind::InvalidInput,
                fmt::format("{}: cannot write picture: {}", path,
                            errno ? std::strerror(errno) : "write error"));
}

}  // namespace placekb::learner::picture
