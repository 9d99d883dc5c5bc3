// What both pictures of learner/render.h draw with (the placement answer's in
// learner/render.cpp, the seat layout's in learner/render_seats.cpp): cairo loaded at run
// time, the colours, the map layout and its primitives, and the PNG / SVG writer. Private to
// those two files.
#pragma once

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "base/dynlib.h"
#include "base/error.h"
#include "base/geometry.h"
#include "learner/grid.h"
#include "learner/placement_query.h"
#include "learner/render.h"

namespace placekb::learner::picture {

// cairo is loaded on first use (base/dynlib.h): only a picture needs it, and it brings
// X11, fontconfig and freetype into every process that links it.
#define PLACEKB_CAIRO_FUNCTIONS(X)       \
  X(cairo_arc)                           \
  X(cairo_create)                        \
  X(cairo_destroy)                       \
  X(cairo_fill)                          \
  X(cairo_get_source)                    \
  X(cairo_image_surface_create)          \
  X(cairo_image_surface_get_data)        \
  X(cairo_image_surface_get_stride)      \
  X(cairo_line_to)                       \
  X(cairo_move_to)                       \
  X(cairo_new_path)                      \
  X(cairo_paint)                         \
  X(cairo_pattern_set_filter)            \
  X(cairo_rectangle)                     \
  X(cairo_restore)                       \
  X(cairo_rotate)                        \
  X(cairo_save)                          \
  X(cairo_scale)                         \
  X(cairo_select_font_face)              \
  X(cairo_set_dash)                      \
  X(cairo_set_font_size)                 \
  X(cairo_set_line_width)                \
  X(cairo_set_source_rgb)                \
  X(cairo_set_source_rgba)               \
  X(cairo_set_source_surface)            \
  X(cairo_show_text)                     \
  X(cairo_status)                        \
  X(cairo_status_to_string)              \
  X(cairo_stroke)                        \
  X(cairo_surface_destroy)               \
  X(cairo_surface_finish)                \
  X(cairo_surface_flush)                 \
  X(cairo_surface_mark_dirty)            \
  X(cairo_surface_status)                \
  X(cairo_surface_write_to_png_stream)   \
  X(cairo_svg_surface_create_for_stream) \
  X(cairo_translate)
PLACEKB_DYNLIB_API(CairoApi, "libcairo.so.2", "drawing costmap pictures", PLACEKB_CAIRO_FUNCTIONS)
inline const CairoApi& cairo() {
  return CairoApi_load();
}

inline constexpr double kMargin = 30;    // px around the map
inline constexpr double kLegendW = 340;  // px for the legend on the right
inline constexpr double kMinMapH = 420;  // px: the legend needs room

struct Rgb {
  double r, g, b;
};

// Colour i of the palette: the ten of the base palette (Tableau 10), then hues stepping by
// the golden angle, so that no two indices share a colour.
Rgb palette(int i);

struct Layout {
  Box world;  // the map area in metres
  double s;   // px per metre
  double map_w, map_h, width, height;
  double px(double x) const { return kMargin + (x - world.xmin) * s; }
  double py(double y) const { return kMargin + (world.ymax - y) * s; }
};

// The map area that covers the answer's grid, components (3 sigma), surface, placed objects
// and keep-out, at o.pixels_per_metre clamped to a sane picture size.
Layout layout(const PlacementAnswer& cm, const Grid& grid, const RenderOptions& o);

void set(cairo_t* cr, Rgb c, double a = 1);
void text(cairo_t* cr, double x, double y, const std::string& s, double size = 12,
          bool bold = false);

// The 1/2/3-sigma ellipses of a component and its mean, labelled with its index.
void draw_ellipses(cairo_t* cr, const Layout& l, const Component& c, Rgb colour, bool label = true);
void arrow(cairo_t* cr, double x0, double y0, double yaw, double len);
// A legend entry's colour: a ring left of the text line at baseline ly.
void legend_swatch(cairo_t* cr, double lx, double ly, Rgb colour);
// The map area's light background.
void draw_map_area(cairo_t* cr, const Layout& l);
// The surface's (table's) outline, where known.
void draw_outline(cairo_t* cr, const Layout& l, const std::optional<Box>& box);

// Error(InvalidInput) naming path unless st is success.
void check(cairo_status_t st, const std::string& path);

// cairo's write function: appends to the std::string at closure.
cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length);

// Writes the picture's bytes to path with placekb's mark in them (base/output_file.h):
// Error(InvalidInput) naming path when it cannot be written.
void save_marked(std::string bytes, const std::string& path, bool svg);

// Writes one picture of layout l to path, as PNG or SVG, drawn by draw(cr). The picture is
// made in memory, then marked as placekb's and written.
template <class Draw>
void write_picture(const Layout& l, const std::string& path, bool svg, Draw&& draw) {
  std::string bytes;
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surf(
      svg ? cairo().cairo_svg_surface_create_for_stream(append_bytes, &bytes, l.width, l.height)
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
    check(cairo().cairo_surface_write_to_png_stream(surf.get(), append_bytes, &bytes), path);
  }
  surf.reset();
  save_marked(std::move(bytes), path, svg);
}

}  // namespace placekb::learner::picture
