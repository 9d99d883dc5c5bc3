// The picture of a learned seat layout (learner/render.h, `placekb seats --png/--svg`):
// the table, each seat with its facing and index, every type's seat-relative model placed
// at every seat, and the legend. Drawn with learner/render_cairo.h.
#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <string>

#include "learner/render.h"
#include "learner/render_cairo.h"

namespace placekb::learner {

namespace {

using namespace picture;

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

void render_seats_png(const SeatPicture& pic, const std::string& path) {
  const Layout l = seat_layout(pic);
  write_picture(l, path, false, [&](cairo_t* cr) { draw_seats(cr, pic, l); });
}

void render_seats_svg(const SeatPicture& pic, const std::string& path) {
  const Layout l = seat_layout(pic);
  write_picture(l, path, true, [&](cairo_t* cr) { draw_seats(cr, pic, l); });
}

}  // namespace placekb::learner
