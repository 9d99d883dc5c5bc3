// Pictures of a placement answer (learner/render.h): the heat map of its grid, the
// components' ellipses and sampled yaw arrows, the placed objects and keep-out, the legend.
// The cairo plumbing both pictures share is learner/render_cairo.h; the seat layout's
// picture is learner/render_seats.cpp.
#include "learner/render.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <set>

#include "learner/render_cairo.h"
#include "learner/sampling.h"

namespace placekb::learner {

namespace {

using namespace picture;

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

}  // namespace placekb::learner
