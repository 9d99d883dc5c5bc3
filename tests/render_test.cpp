// learner/render: the PNG and SVG files are written, non-empty, with sane dimensions,
// and the heat map lands where the grid says (checked on the PNG's pixels).
#include "learner/render.h"

#include <cairo.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/cairo_support.h"
#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::learner;

namespace {

Costmap thesis_like() {
  Costmap cm;
  cm.type = "SpoonSoup";
  cm.key = {"KITCHEN", "THOMAS", "TABLE-SETTING", "rectangular_table"};
  cm.surface = "IslandArea";
  cm.surface_box = Box{-1.32, 0.565, -0.515, 3.02};
  Component a;
  a.index = 0;
  a.weight = 0.6;
  a.mean = {-0.7, 1.2};
  a.cov << 0.002, 0.0008, 0.0008, 0.004;
  a.yaw_mu = 0.1;
  a.yaw_kappa = 20;
  Component b = a;
  b.index = 2;
  b.weight = 0.4;
  b.mean = {-1.1, 2.4};
  b.cov << 0.001, 0, 0, 0.001;
  b.yaw_mu = 3.1;
  cm.components = {a, b};
  cm.rule = CostmapRule::Relation;
  cm.anchor = "BowlLarge";
  cm.placed = {{"BowlLarge", -0.8, 1.2, 0}};
  return cm;
}

}  // namespace

TEST_CASE("render_png writes a PNG of sane size whose hottest pixel is at the peak component") {
  test::TempDir dir("render");
  auto cm = thesis_like();
  auto g = make_grid(cm, 0.01);
  const auto path = dir.file("costmap.png");
  RenderOptions o;
  o.samples = 0;  // no arrows over the heat map for the pixel check
  o.pixels_per_metre = 300;
  render_png(thesis_answer(cm), g, path, o);
  REQUIRE(std::filesystem::exists(path));
  CHECK(std::filesystem::file_size(path) > 2000);

  auto* img = cairo_image_surface_create_from_png(path.c_str());
  REQUIRE(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS);
  const int w = cairo_image_surface_get_width(img), h = cairo_image_surface_get_height(img);
  // The table is 0.805 x 2.455 m at 300 px/m plus margins and a legend.
  CHECK(w > 0.805 * 300);
  CHECK(w < 2000);
  CHECK(h > 2.455 * 300);
  CHECK(h < 2000);
  // A pixel near the peak component's mean is dark (high value), one in an empty
  // corner of the table is the ramp's white. Map px = 30 + (x - xmin) * s, with
  // world xmin = -1.32 - 0.05 and ymax = 3.02 + 0.05 (the picture's padding).
  auto pixel = [&](double x, double y) {
    const int px = static_cast<int>(30 + (x - (-1.37)) * 300);
    const int py = static_cast<int>(30 + (3.07 - y) * 300);
    const unsigned char* d = cairo_image_surface_get_data(img);
    const auto* p =
        reinterpret_cast<const uint32_t*>(d + py * cairo_image_surface_get_stride(img)) + px;
    return std::array<int, 3>{static_cast<int>((*p >> 16) & 255), static_cast<int>((*p >> 8) & 255),
                              static_cast<int>(*p & 255)};
  };
  auto hot = pixel(-1.1 - 0.012, 2.4 - 0.012);  // b is the peak: 63.7 > 35.2
  auto cold = pixel(-0.6, 2.9);
  CHECK(hot[0] + hot[1] + hot[2] < 400);
  CHECK(cold[0] + cold[1] + cold[2] > 700);
  cairo_surface_destroy(img);
}

TEST_CASE("render_svg writes an SVG document; an empty costmap still renders") {
  test::TempDir dir("render");
  auto cm = thesis_like();
  auto g = make_grid(cm, 0.02);
  render_svg(thesis_answer(cm), g, dir.file("c.svg"));
  std::ifstream in(dir.file("c.svg"));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string svg = ss.str();
  CHECK(svg.find("<svg") != std::string::npos);
  CHECK(svg.find("</svg>") != std::string::npos);
  CHECK(svg.size() > 2000);

  Costmap empty = cm;
  empty.components.clear();
  empty.rule = CostmapRule::Empty;
  auto eg = make_grid(empty);
  render_png(thesis_answer(empty), eg, dir.file("empty.png"));
  CHECK(std::filesystem::file_size(dir.file("empty.png")) > 500);
  CHECK_THROWS_AS(render_png(thesis_answer(cm), g, dir.file("no/such/dir/x.png")), Error);
}

TEST_CASE("render_seats_png draws each seat as a black dot where the seat is") {
  test::TempDir dir("render");
  SeatPicture pic;
  pic.title = "learned seats (2)";
  pic.table = Box{-1.32, 0.565, -0.515, 3.02};
  pic.pixels_per_metre = 300;
  pic.seats = {{-0.67, 1.05, 3.14159, 0.6}, {-1.17, 2.40, 0.0, 0.4}};
  Component c;
  c.index = 0;
  c.weight = 1;
  c.mean = {-0.67, 1.25};  // a spoon right of seat 0, looking from the person
  c.cov << 0.0004, 0, 0, 0.002;
  pic.types = {{"SpoonSoup", {c}}};
  const auto path = dir.file("seats.png");
  render_seats_png(pic, path);
  auto* img = cairo_image_surface_create_from_png(path.c_str());
  REQUIRE(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS);
  // Map px = 30 + (x - xmin) * s with the picture's 5 cm padding (as above).
  auto pixel = [&](double x, double y) {
    const int px = static_cast<int>(30 + (x - (-1.37)) * 300);
    const int py = static_cast<int>(30 + (3.07 - y) * 300);
    const unsigned char* d = cairo_image_surface_get_data(img);
    const auto* p =
        reinterpret_cast<const uint32_t*>(d + py * cairo_image_surface_get_stride(img)) + px;
    return ((*p >> 16) & 255) + ((*p >> 8) & 255) + (*p & 255);
  };
  CHECK(pixel(-0.67, 1.05) < 60);  // seat 0's dot
  CHECK(pixel(-1.17, 2.40) < 60);  // seat 1's dot
  CHECK(pixel(-0.9, 2.0) > 700);   // empty table
  cairo_surface_destroy(img);

  const auto svg = dir.file("seats.svg");
  render_seats_svg(pic, svg);
  std::ifstream in(svg);
  std::stringstream ss;
  ss << in.rdbuf();
  CHECK(ss.str().find("</svg>") != std::string::npos);
  CHECK_THROWS_AS(render_seats_png(pic, dir.file("no/such/dir/x.png")), Error);
}
