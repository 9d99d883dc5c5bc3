// Pictures of a placement answer and of a seat layout (learner/render.h). One file past
// 500 lines on purpose: both pictures draw through the same private cairo plumbing (the
// function table loaded at run time, colours, the map layout, arrows, outlines, the PNG
// and SVG writers), which would otherwise become a header of its own for two callers.
#include "learner/render.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <set>

#include "base/dynlib.h"
#include "learner/sampling.h"

namespace placekb::learner {

namespace {

// cairo is loaded on first use (base/dynlib.h): only a picture needs it, and it brings
// X11, fontconfig and freetype into every process that links it.
#define PLACEKB_CAIRO_FUNCTIONS(X)  \
  X(cairo_arc)                      \
  X(cairo_create)                   \
  X(cairo_destroy)                  \
  X(cairo_fill)                     \
  X(cairo_get_source)               \
  X(cairo_image_surface_create)     \
  X(cairo_image_surface_get_data)   \
  X(cairo_image_surface_get_stride) \
  X(cairo_line_to)                  \
  X(cairo_move_to)                  \
  X(cairo_new_path)                 \
  X(cairo_paint)                    \
  X(cairo_pattern_set_filter)       \
  X(cairo_rectangle)                \
  X(cairo_restore)                  \
  X(cairo_rotate)                   \
  X(cairo_save)                     \
  X(cairo_scale)                    \
  X(cairo_select_font_face)         \
  X(cairo_set_dash)                 \
  X(cairo_set_font_size)            \
  X(cairo_set_line_width)           \
  X(cairo_set_source_rgb)           \
  X(cairo_set_source_rgba)          \
  X(cairo_set_source_surface)       \
  X(cairo_show_text)                \
  X(cairo_status)                   \
  X(cairo_status_to_string)         \
  X(cairo_stroke)                   \
  X(cairo_surface_destroy)          \
  X(cairo_surface_finish)           \
  X(cairo_surface_flush)            \
  X(cairo_surface_mark_dirty)       \
  X(cairo_surface_status)           \
  X(cairo_surface_write_to_png)     \
  X(cairo_svg_surface_create)       \
  X(cairo_translate)
PLACEKB_DYNLIB_API(CairoApi, "libcairo.so.2", "drawing costmap pictures", PLACEKB_CAIRO_FUNCTIONS)
const CairoApi& cairo() {
  return CairoApi_load();
}

constexpr double kMargin = 30;    // px around the map
constexpr double kLegendW = 340;  // px for the legend on the right
constexpr double kMinMapH = 420;  // px: the legend needs room

struct Rgb {
  double r, g, b;
};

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

// A perceptual ramp (magma-like, from white through yellow and orange to dark purple)
// so that 0 is the paper colour and 1 stands out.
Rgb heat(double v) {
  static constexpr std::array<Rgb, 5> stops{{{1.00, 1.00, 1.00},
                                             {0.99, 0.91, 0.55},
                                             {0.98, 0.55, 0.24},
                                             {0.80, 0.22, 0.33},
                                             {0.35, 0.06, 0.43}}};
  v = std::clamp(v, 0.0, 1.0) * (stops.size() - 1);
  const size_t i = std::min(static_cast<size_t>(v), stops.size() - 2);
  const double t = v - static_cast<double>(i);
  const auto& a = stops[i];
  const auto& b = stops[i + 1];
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

struct Layout {
  Box world;  // the map area in metres
  double s;   // px per metre
  double map_w, map_h, width, height;
  double px(double x) const { return kMargin + (x - world.xmin) * s; }
  double py(double y) const { return kMargin + (world.ymax - y) * s; }
};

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

void set(cairo_t* cr, Rgb c, double a = 1) {
  cairo().cairo_set_source_rgba(cr, c.r, c.g, c.b, a);
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size = 12,
          bool bold = false) {
  cairo().cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                                 bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo().cairo_set_font_size(cr, size);
  cairo().cairo_move_to(cr, x, y);
  cairo().cairo_show_text(cr, s.c_str());
}

void draw_heat(cairo_t* cr, const Layout& l, const Grid& g) {
  if (g.cols == 0 || g.rows == 0) return;
  auto* img = cairo().cairo_image_surface_create(CAIRO_FORMAT_RGB24, g.cols, g.rows);
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> guard(
      img, cairo().cairo_surface_destroy);
  cairo().cairo_surface_flush(img);
  unsigned char* data = cairo().cairo_image_surface_get_data(img);
  const int stride = cairo().cairo_image_surface_get_stride(img);
  for (int r = 0; r < g.rows; ++r) {
    // Image row 0 is the top: grid row r (row 0 = lowest y) goes to image row rows-1-r.
    auto* line = reinterpret_cast<uint32_t*>(data + static_cast<size_t>(g.rows - 1 - r) * stride);
    for (int c = 0; c < g.cols; ++c) {
      const Rgb h = heat(g.at(r, c));
      line[c] = (static_cast<uint32_t>(h.r * 255 + 0.5) << 16) |
                (static_cast<uint32_t>(h.g * 255 + 0.5) << 8) |
                static_cast<uint32_t>(h.b * 255 + 0.5);
    }
  }
  cairo().cairo_surface_mark_dirty(img);
  cairo().cairo_save(cr);
  cairo().cairo_translate(cr, l.px(g.origin_x), l.py(g.origin_y + g.rows * g.resolution));
  cairo().cairo_scale(cr, g.resolution * l.s, g.resolution * l.s);
  cairo().cairo_set_source_surface(cr, img, 0, 0);
  cairo().cairo_pattern_set_filter(cairo().cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo().cairo_rectangle(cr, 0, 0, g.cols, g.rows);
  cairo().cairo_fill(cr);
  cairo().cairo_restore(cr);
}

void draw_ellipses(cairo_t* cr, const Layout& l, const Component& c, Rgb colour,
                   bool label = true) {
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

// A legend entry's colour: a ring left of the text line at baseline ly.
void legend_swatch(cairo_t* cr, double lx, double ly, Rgb colour) {
  set(cr, colour);
  cairo().cairo_set_line_width(cr, 2);
  cairo().cairo_new_path(cr);
  cairo().cairo_arc(cr, lx + 7, ly - 4, 6, 0, 2 * std::numbers::pi);
  cairo().cairo_stroke(cr);
}

// The map area's light background.
void draw_map_area(cairo_t* cr, const Layout& l) {
  cairo().cairo_set_source_rgb(cr, 0.97, 0.97, 0.97);
  cairo().cairo_rectangle(cr, kMargin, kMargin, l.map_w, l.map_h);
  cairo().cairo_fill(cr);
}

// The surface's (table's) outline, where known.
void draw_outline(cairo_t* cr, const Layout& l, const std::optional<Box>& box) {
  if (!box) return;
  const auto& b = *box;
  cairo().cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
  cairo().cairo_set_line_width(cr, 2.5);
  cairo().cairo_rectangle(cr, l.px(b.xmin), l.py(b.ymax), (b.xmax - b.xmin) * l.s,
                          (b.ymax - b.ymin) * l.s);
  cairo().cairo_stroke(cr);
}

// The path of a footprint at (x, y): a box along its yaw, or (no yaw: the circle the
// keep-out tests, SPEC §8) a circle.
void footprint_path(cairo_t* cr, const Layout& l, Footprint f, double x, double y,
                    std::optional<double> yaw) {
  if (!yaw) f = without_yaw(f);
  cairo().cairo_new_path(cr);
  if (f.shape == Footprint::Shape::Circle) {
    cairo().cairo_arc(cr, l.px(x), l.py(y), 0.5 * f.length * l.s, 0, 2 * std::numbers::pi);
    return;
  }
  cairo().cairo_save(cr);
  cairo().cairo_translate(cr, l.px(x), l.py(y));
  cairo().cairo_rotate(cr, -*yaw);  // device y points down
  cairo().cairo_rectangle(cr, -0.5 * f.length * l.s, -0.5 * f.width * l.s, f.length * l.s,
                          f.width * l.s);
  cairo().cairo_restore(cr);
}

std::string footprint_text(const Footprint& f) {
  if (f.shape == Footprint::Shape::Circle) return fmt::format("circle {:g} m", f.length);
  return fmt::format("box {:g} x {:g} m", f.length, f.width);
}

// One colour per placed type, by name, taken after every component's colour so that a
// placed object never looks like a component.
std::map<std::string, Rgb> type_colours(const PlacementAnswer& a) {
  std::set<std::string> types;
  for (const auto& p : a.placed) types.insert(p.type);
  for (const auto& k : a.keepout) types.insert(k.type);
  int i = 0;
  for (const auto& c : a.components) i = std::max(i, c.index + 1);
  std::map<std::string, Rgb> out;
  for (const auto& t : types) out[t] = palette(i++);
  return out;
}

}  // namespace

PictureText picture_text(const PlacementAnswer& a, const RenderOptions& o) {
  PictureText t;
  t.title = o.title.empty() ? fmt::format("{} ({})", a.type, role_name(a.role)) : o.title;
  t.model = fmt::format("{} model", model_name(a.model));
  t.key = fmt::format("{} / {} / {} / {}", a.key.kitchen, a.key.human, a.key.context, a.key.table);
  t.rule = fmt::format("rule: {}{}   on: {}", a.rule, a.anchor.empty() ? "" : " via " + a.anchor,
                       a.surface.value_or("?"));
  const bool arr = a.model == AnsweringModel::Arrangement;
  for (const auto& p : a.placed) {
    std::string label = p.type;
    if (arr) label += p.covers >= 0 ? fmt::format(" (seat {})", p.covers) : " (table)";
    t.placed.push_back(std::move(label));
  }
  t.placed_count =
      fmt::format("placed objects ({}){}", a.placed.size(),
                  a.ignored.empty() ? "" : fmt::format(", {} ignored", a.ignored.size()));
  return t;
}

namespace {

bool negligible(const Component& c, double heaviest) {
  return c.weight < kNegligibleShare * heaviest;
}

void draw(cairo_t* cr, const PlacementAnswer& cm, const Grid& g, const RenderOptions& o,
          const Layout& l) {
  cairo().cairo_set_source_rgb(cr, 1, 1, 1);
  cairo().cairo_paint(cr);
  const PictureText words = picture_text(cm, o);
  const auto colours = type_colours(cm);
  double heaviest = 0;
  for (const auto& c : cm.components) heaviest = std::max(heaviest, c.weight);

  // Map frame: a light frame around the area, the heat map, the surface outline.
  draw_map_area(cr, l);
  draw_heat(cr, l, g);
  draw_outline(cr, l, cm.surface_box);

  // The keep-out (arrangement): every placed object's footprint, shaded; the grid is 0
  // where the new object would overlap one.
  for (const auto& k : cm.keepout) {
    const Rgb c = colours.at(k.type);
    footprint_path(cr, l, k.footprint, k.x, k.y, k.yaw);
    set(cr, c, 0.25);
    cairo().cairo_fill(cr);
    footprint_path(cr, l, k.footprint, k.x, k.y, k.yaw);
    set(cr, c);
    cairo().cairo_set_line_width(cr, 1.5);
    cairo().cairo_stroke(cr);
  }
  // The thesis model keeps no keep-out: its placed objects' footprints are outlines only.
  if (!cm.has_keepout) {
    const double dash[] = {4, 3};
    for (const auto& p : cm.placed) {
      footprint_path(cr, l, p.footprint, p.x, p.y, p.yaw);
      set(cr, colours.at(p.type), 0.8);
      cairo().cairo_set_line_width(cr, 1.2);
      cairo().cairo_set_dash(cr, dash, 2, 0);
      cairo().cairo_stroke(cr);
    }
    cairo().cairo_set_dash(cr, nullptr, 0, 0);
  }

  for (const auto& c : cm.components) {
    if (negligible(c, heaviest)) {
      // Only where it is: a small dotted ring, so it is not mistaken for a place.
      const double dot[] = {1.5, 2.5};
      set(cr, palette(c.index), 0.7);
      cairo().cairo_set_line_width(cr, 1);
      cairo().cairo_set_dash(cr, dot, 2, 0);
      cairo().cairo_new_path(cr);
      cairo().cairo_arc(cr, l.px(c.mean.x()), l.py(c.mean.y()), 5, 0, 2 * std::numbers::pi);
      cairo().cairo_stroke(cr);
      cairo().cairo_set_dash(cr, nullptr, 0, 0);
      continue;
    }
    draw_ellipses(cr, l, c, palette(c.index));
  }

  if (!cm.components.empty() && o.samples > 0) {
    Sampler sampler(o.seed);
    cairo().cairo_set_source_rgba(cr, 0.05, 0.2, 0.55, 0.9);
    cairo().cairo_set_line_width(cr, 1.5);
    for (int i = 0; i < o.samples; ++i) {
      const auto p = sample_pose(cm, sampler);
      if (!p) break;
      cairo().cairo_new_path(cr);
      cairo().cairo_arc(cr, l.px(p->x), l.py(p->y), 2, 0, 2 * std::numbers::pi);
      cairo().cairo_fill(cr);
      arrow(cr, l.px(p->x), l.py(p->y), p->yaw, 0.06 * l.s);
    }
  }

  auto cross = [&](double x, double y, double r) {
    cairo().cairo_set_line_width(cr, 3);
    cairo().cairo_move_to(cr, x - r, y - r);
    cairo().cairo_line_to(cr, x + r, y + r);
    cairo().cairo_move_to(cr, x - r, y + r);
    cairo().cairo_line_to(cr, x + r, y - r);
    cairo().cairo_stroke(cr);
  };
  for (size_t i = 0; i < cm.placed.size(); ++i) {
    const auto& p = cm.placed[i];
    const double x = l.px(p.x), y = l.py(p.y), r = 7;
    set(cr, colours.at(p.type));
    cross(x, y, r);
    cairo().cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, x + r + 3, y + 4, words.placed[i], 11);
  }
  for (const auto& p : cm.ignored) {
    const double x = l.px(p.x), y = l.py(p.y);
    cairo().cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
    cross(x, y, 5);
    text(cr, x + 9, y + 4, p.type + " (ignored)", 10);
  }

  // Axes ticks every 0.5 m along the map's lower and left edges.
  cairo().cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  cairo().cairo_set_line_width(cr, 1);
  for (double x = std::ceil(l.world.xmin * 2) / 2; x <= l.world.xmax; x += 0.5) {
    cairo().cairo_move_to(cr, l.px(x), kMargin + l.map_h);
    cairo().cairo_line_to(cr, l.px(x), kMargin + l.map_h + 5);
    cairo().cairo_stroke(cr);
    text(cr, l.px(x) - 10, kMargin + l.map_h + 17, fmt::format("{:.1f}", x), 10);
  }
  for (double y = std::ceil(l.world.ymin * 2) / 2; y <= l.world.ymax; y += 0.5) {
    cairo().cairo_move_to(cr, kMargin - 5, l.py(y));
    cairo().cairo_line_to(cr, kMargin, l.py(y));
    cairo().cairo_stroke(cr);
    text(cr, 2, l.py(y) + 4, fmt::format("{:.1f}", y), 10);
  }

  // Legend.
  double lx = kMargin * 2 + l.map_w, ly = kMargin + 6;
  cairo().cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, lx, ly, words.title, 15, true);
  ly += 18;
  text(cr, lx, ly, words.model, 11);
  ly += 15;
  text(cr, lx, ly, words.key, 10);
  ly += 16;
  text(cr, lx, ly, words.rule, 11);
  ly += 24;
  // Colour bar.
  for (int i = 0; i < 200; ++i) {
    set(cr, heat(i / 199.0));
    cairo().cairo_rectangle(cr, lx + i, ly, 1.2, 12);
    cairo().cairo_fill(cr);
  }
  cairo().cairo_set_source_rgb(cr, 0, 0, 0);
  cairo().cairo_set_line_width(cr, 0.8);
  cairo().cairo_rectangle(cr, lx, ly, 200, 12);
  cairo().cairo_stroke(cr);
  text(cr, lx - 3, ly + 24, "0", 10);
  text(cr, lx + 197, ly + 24, "1", 10);
  text(cr, lx, ly + 40,
       fmt::format("density / max, {:g} m cells{}", g.resolution,
                   cm.has_keepout ? ", keep-out masked" : ""),
       10);
  ly += 62;
  if (cm.components.empty()) {
    text(cr, lx, ly, "empty costmap: nothing left", 12, true);
    ly += 18;
  }
  // Room for the lines below the component list: marks, placed types, keep-out.
  const double reserved = 100 + 15.0 * static_cast<double>(colours.size());
  size_t shown = 0;
  for (size_t i = 0; i < cm.components.size(); ++i) {
    if (ly > l.height - reserved) break;
    const auto& c = cm.components[i];
    legend_swatch(cr, lx, ly, palette(c.index));
    cairo().cairo_set_source_rgb(cr, 0, 0, 0);
    std::string seat;
    if (i < cm.seat_of.size())
      seat = cm.seat_of[i] < 0 ? "table  " : fmt::format("seat {}  ", cm.seat_of[i]);
    text(cr, lx + 20, ly,
         fmt::format("#{}  {}w {:.3f}  ({:.3f}, {:.3f})  yaw {:.2f}{}", c.index, seat, c.weight,
                     c.mean.x(), c.mean.y(), c.yaw_mu,
                     negligible(c, heaviest) ? "  negligible" : ""),
         10);
    ly += 16;
    ++shown;
  }
  if (shown < cm.components.size()) {
    text(cr, lx + 20, ly, fmt::format("... {} more", cm.components.size() - shown), 10);
    ly += 16;
  }
  ly += 8;
  cairo().cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, lx, ly,
       fmt::format("ellipses: 1, 2, 3 sigma; dotted ring: w < {:g} x the top", kNegligibleShare),
       10);
  ly += 15;
  cairo().cairo_set_source_rgba(cr, 0.05, 0.2, 0.55, 0.9);
  cairo().cairo_set_line_width(cr, 1.5);
  arrow(cr, lx + 2, ly - 4, 0, 14);
  cairo().cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, lx + 22, ly,
       fmt::format("{} sampled poses (seed {}){}", o.samples, o.seed,
                   cm.has_keepout ? ", avoiding the keep-out" : ""),
       10);
  ly += 15;
  text(cr, lx, ly + 2, words.placed_count, 10);
  ly += 17;
  for (const auto& [type, c] : colours) {
    set(cr, c);
    cairo().cairo_set_line_width(cr, 2.5);
    cairo().cairo_move_to(cr, lx + 2, ly - 8);
    cairo().cairo_line_to(cr, lx + 12, ly + 1);
    cairo().cairo_move_to(cr, lx + 2, ly + 1);
    cairo().cairo_line_to(cr, lx + 12, ly - 8);
    cairo().cairo_stroke(cr);
    cairo().cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, lx + 22, ly, type, 10);
    ly += 15;
  }
  if (cm.has_keepout) {
    set(cr, {0.4, 0.4, 0.4}, 0.35);
    cairo().cairo_rectangle(cr, lx + 1, ly - 9, 12, 10);
    cairo().cairo_fill(cr);
    cairo().cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, lx + 22, ly,
         fmt::format("keep-out: {} footprints; own {}", cm.keepout.size(),
                     footprint_text(cm.footprint)),
         10);
  } else {
    text(cr, lx + 22, ly, "dashed: placed footprints (no keep-out in this model)", 10);
  }
  ly += 15;
  if (cm.surface_box) {
    cairo().cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    cairo().cairo_set_line_width(cr, 2.5);
    cairo().cairo_rectangle(cr, lx + 1, ly - 9, 12, 10);
    cairo().cairo_stroke(cr);
    cairo().cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, lx + 22, ly, fmt::format("{} outline", cm.surface.value_or("surface")), 10);
  }
}

void check(cairo_status_t st, const std::string& path) {
  if (st != CAIRO_STATUS_SUCCESS)
    throw Error(Error::Kind::InvalidInput, fmt::format("{}: cannot write picture: {}", path,
                                                       cairo().cairo_status_to_string(st)));
}

}  // namespace

namespace {

// Writes one picture of layout l to path, as PNG or SVG, drawn by draw(cr).
template <class Draw>
void write_picture(const Layout& l, const std::string& path, bool svg, Draw&& draw) {
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surf(
      svg ? cairo().cairo_svg_surface_create(path.c_str(), l.width, l.height)
          : cairo().cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(l.width),
                                               static_cast<int>(l.height)),
      cairo().cairo_surface_destroy);
  check(cairo().cairo_surface_status(surf.get()), path);
  {
    std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo().cairo_create(surf.get()),
                                                          cairo().cairo_destroy);
    draw(cr.get());
    check(cairo().cairo_status(cr.get()), path);
  }
  if (svg) {
    cairo().cairo_surface_finish(surf.get());
    check(cairo().cairo_surface_status(surf.get()), path);
  } else {
    cairo().cairo_surface_flush(surf.get());
    check(cairo().cairo_surface_write_to_png(surf.get(), path.c_str()), path);
  }
}

// The seat picture's map area: everything its table, seats and components cover.
Layout seat_layout(const SeatPicture& pic) {
  PlacementAnswer cm;
  for (const auto& t : pic.types)
    cm.components.insert(cm.components.end(), t.components.begin(), t.components.end());
  cm.surface_box = pic.table;
  for (const auto& s : pic.seats) {
    PlacementAnswer::Placed p;
    p.x = s.x;
    p.y = s.y;
    cm.placed.push_back(p);
  }
  RenderOptions o;
  o.pixels_per_metre = pic.pixels_per_metre;
  return layout(cm, Grid{}, o);
}

void draw_seats(cairo_t* cr, const SeatPicture& pic, const Layout& l) {
  cairo().cairo_set_source_rgb(cr, 1, 1, 1);
  cairo().cairo_paint(cr);
  draw_map_area(cr, l);
  draw_outline(cr, l, pic.table);
  for (size_t t = 0; t < pic.types.size(); ++t)
    for (const auto& c : pic.types[t].components)
      draw_ellipses(cr, l, c, palette(static_cast<int>(t)), /*label=*/false);
  for (size_t i = 0; i < pic.seats.size(); ++i) {
    const auto& s = pic.seats[i];
    const double x = l.px(s.x), y = l.py(s.y);
    cairo().cairo_set_source_rgb(cr, 0, 0, 0);
    cairo().cairo_new_path(cr);
    cairo().cairo_arc(cr, x, y, 6, 0, 2 * std::numbers::pi);
    cairo().cairo_fill(cr);
    cairo().cairo_set_line_width(cr, 2.5);
    arrow(cr, x, y, s.facing, 0.12 * l.s);
    // The index behind the seat, on the person's side.
    const double bx = x - std::cos(s.facing) * 22, by = y + std::sin(s.facing) * 22;
    text(cr, bx - 4, by + 5, fmt::format("{}", i), 14, true);
  }
  double lx = kMargin * 2 + l.map_w, ly = kMargin + 6;
  cairo().cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, lx, ly, pic.title, 15, true);
  ly += 18;
  text(cr, lx, ly, pic.subtitle, 10);
  ly += 24;
  cairo().cairo_set_line_width(cr, 2.5);
  arrow(cr, lx + 2, ly - 4, 0, 18);
  text(cr, lx + 26, ly, "seat: facing into the table, index behind", 10);
  ly += 20;
  for (const auto& s : pic.seats) {
    const size_t i = static_cast<size_t>(&s - pic.seats.data());
    text(cr, lx, ly,
         fmt::format("seat {}  ({:.3f}, {:.3f})  facing {:.2f}  weight {:.3f}", i, s.x, s.y,
                     s.facing, s.weight),
         10);
    ly += 14;
  }
  ly += 10;
  for (size_t t = 0; t < pic.types.size(); ++t) {
    legend_swatch(cr, lx, ly, palette(static_cast<int>(t)));
    cairo().cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, lx + 20, ly,
         fmt::format("{} ({} components)", pic.types[t].type, pic.types[t].components.size()), 10);
    ly += 16;
    if (ly > l.height - 40) break;
  }
  ly += 8;
  text(cr, lx, ly, "ellipses: 1, 2, 3 sigma (dashed)", 10);
}

}  // namespace

void render_png(const PlacementAnswer& cm, const Grid& grid, const std::string& path,
                const RenderOptions& opts) {
  const Layout l = layout(cm, grid, opts);
  write_picture(l, path, false, [&](cairo_t* cr) { draw(cr, cm, grid, opts, l); });
}

void render_svg(const PlacementAnswer& cm, const Grid& grid, const std::string& path,
                const RenderOptions& opts) {
  const Layout l = layout(cm, grid, opts);
  write_picture(l, path, true, [&](cairo_t* cr) { draw(cr, cm, grid, opts, l); });
}

void render_seats_png(const SeatPicture& pic, const std::string& path) {
  const Layout l = seat_layout(pic);
  write_picture(l, path, false, [&](cairo_t* cr) { draw_seats(cr, pic, l); });
}

void render_seats_svg(const SeatPicture& pic, const std::string& path) {
  const Layout l = seat_layout(pic);
  write_picture(l, path, true, [&](cairo_t* cr) { draw_seats(cr, pic, l); });
}

}  // namespace placekb::learner
