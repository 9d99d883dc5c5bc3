#include "learner/footprint.h"

#include "db/aliases.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/csv.h"
#include "base/error.h"

namespace placekb::learner {

namespace {

struct Corners {
  Eigen::Vector2d c[4];
};

Corners box_corners(const Footprint& f, const Pose& p) {
  const Eigen::Vector2d u(std::cos(p.yaw), std::sin(p.yaw)), v(-u.y(), u.x());
  const Eigen::Vector2d o(p.x, p.y);
  const double a = f.length / 2, b = f.width / 2;
  return {{o + a * u + b * v, o - a * u + b * v, o - a * u - b * v, o + a * u - b * v}};
}

// Separating axis test of two convex quadrilaterals.
bool boxes_overlap(const Corners& A, const Corners& B) {
  for (const Corners* P : {&A, &B}) {
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector2d edge = P->c[e + 1] - P->c[e];
      const Eigen::Vector2d axis(-edge.y(), edge.x());
      double amin = std::numeric_limits<double>::infinity(), amax = -amin;
      double bmin = amin, bmax = -amin;
      for (int i = 0; i < 4; ++i) {
        const double pa = axis.dot(A.c[i]), pb = axis.dot(B.c[i]);
        amin = std::min(amin, pa);
        amax = std::max(amax, pa);
        bmin = std::min(bmin, pb);
        bmax = std::max(bmax, pb);
      }
      if (amax <= bmin || bmax <= amin) return false;
    }
  }
  return true;
}

bool circle_box_overlap(const Footprint& circle, const Pose& pc, const Footprint& box,
                        const Pose& pb) {
  // The circle's centre in the box's frame, then the nearest point of the box.
  const double dx = pc.x - pb.x, dy = pc.y - pb.y;
  const double c = std::cos(pb.yaw), s = std::sin(pb.yaw);
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  const double qx = std::clamp(lx, -box.length / 2, box.length / 2);
  const double qy = std::clamp(ly, -box.width / 2, box.width / 2);
  const double r = circle.length / 2;
  return (lx - qx) * (lx - qx) + (ly - qy) * (ly - qy) < r * r;
}

}  // namespace

FootprintTable default_footprints() {
  using S = Footprint::Shape;
  return {
      {"BowlLarge", {S::Circle, 0.16, 0.16}},
      {"PlateClassic28", {S::Circle, 0.28, 0.28}},
      {"SpoonSoup", {S::Box, 0.18, 0.04}},
      {"SpoonDessert", {S::Box, 0.14, 0.03}},
      {"KnifeTable", {S::Box, 0.22, 0.025}},
      {"ForkTable", {S::Box, 0.19, 0.03}},
      {"Cup", {S::Circle, 0.09, 0.09}},
      {"GlassRound", {S::Circle, 0.08, 0.08}},
      {"GlassTall", {S::Circle, 0.07, 0.07}},
      {"JaNougatBits", {S::Box, 0.19, 0.07}},
      {"KoellnMuesliKnusperHonigNuss", {S::Box, 0.19, 0.07}},
      {"KoellnMuesliCranberry", {S::Box, 0.19, 0.07}},
      {"BaerenMarkeFrischeAlpenmilch38", {S::Box, 0.07, 0.07}},
      {"HohesCOrange", {S::Circle, 0.08, 0.08}},
      {"*", {S::Circle, 0.10, 0.10}},
  };
}

FootprintTable read_footprints(const std::string& path, FootprintTable base) {
  std::ifstream in(path);
  if (!in) throw Error(Error::Kind::InvalidInput, fmt::format("{}: cannot open", path));
  std::stringstream ss;
  ss << in.rdbuf();
  const auto records = parse_csv(ss.str(), path);
  for (size_t i = 0; i < records.size(); ++i) {
    const auto& rec = records[i];
    if (i == 0) continue;  // header
    if (rec.fields.size() == 1 && rec.fields[0].empty()) continue;
    auto bad = [&](const std::string& what) {
      return Error(Error::Kind::InvalidInput,
                   fmt::format("{}:{}: {} (expected type,shape,length,width with shape circle or "
                               "box and sizes in metres)",
                               path, rec.line, what));
    };
    if (rec.fields.size() < 3 || rec.fields.size() > 4) throw bad("wrong number of fields");
    Footprint f;
    if (rec.fields[1] == "circle")
      f.shape = Footprint::Shape::Circle;
    else if (rec.fields[1] == "box")
      f.shape = Footprint::Shape::Box;
    else
      throw bad(fmt::format("unknown shape '{}'", rec.fields[1]));
    auto number = [&](const std::string& s) {
      size_t used = 0;
      double v = 0;
      try {
        v = std::stod(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != s.size() || s.empty() || !(v > 0)) throw bad(fmt::format("bad size '{}'", s));
      return v;
    };
    f.length = number(rec.fields[2]);
    if (f.shape == Footprint::Shape::Box) {
      if (rec.fields.size() < 4) throw bad("a box needs a width");
      f.width = number(rec.fields[3]);
    } else {
      f.width = f.length;
    }
    base[rec.fields[0]] = f;
  }
  return base;
}

Footprint footprint_of(const FootprintTable& t, const std::string& type) {
  if (auto it = t.find(type); it != t.end()) return it->second;
  // A type without a row (another kitchen's names) by the words of its name, with the
  // sizes of the built-in table's types of that kind; then the table's fallback.
  using S = Footprint::Shape;
  static const std::pair<const char*, Footprint> kWords[] = {
      {"bowl", {S::Circle, 0.16, 0.16}},   {"plate", {S::Circle, 0.26, 0.26}},
      {"saucer", {S::Circle, 0.15, 0.15}}, {"teaspoon", {S::Box, 0.13, 0.03}},
      {"spoon", {S::Box, 0.17, 0.04}},     {"fork", {S::Box, 0.19, 0.03}},
      {"knife", {S::Box, 0.22, 0.025}},    {"cup", {S::Circle, 0.09, 0.09}},
      {"mug", {S::Circle, 0.09, 0.09}},    {"glass", {S::Circle, 0.08, 0.08}},
  };
  for (const auto& [w, f] : kWords)
    if (db::type_has_word(type, w)) return f;
  if (auto it = t.find("*"); it != t.end()) return it->second;
  return {};
}

bool footprints_overlap(const Footprint& a, const Pose& pa, const Footprint& b, const Pose& pb) {
  using S = Footprint::Shape;
  if (a.shape == S::Circle && b.shape == S::Circle) {
    const double r = (a.length + b.length) / 2;
    return std::hypot(pa.x - pb.x, pa.y - pb.y) < r;
  }
  if (a.shape == S::Circle) return circle_box_overlap(a, pa, b, pb);
  if (b.shape == S::Circle) return circle_box_overlap(b, pb, a, pa);
  return boxes_overlap(box_corners(a, pa), box_corners(b, pb));
}

Footprint without_yaw(const Footprint& f) {
  if (f.shape == Footprint::Shape::Circle) return f;
  const double d = std::hypot(f.length, f.width);
  return {Footprint::Shape::Circle, d, d};
}

const char* shape_name(Footprint::Shape s) {
  return s == Footprint::Shape::Box ? "box" : "circle";
}

std::vector<FootprintRow> list_footprints(const db::Store& store) {
  std::vector<FootprintRow> out;
  auto q = store.cached("SELECT type, shape, length, width, builtin FROM footprints ORDER BY type");
  while (q->step()) {
    FootprintRow r;
    r.type = q->text(0);
    r.footprint.shape = q->text(1) == "box" ? Footprint::Shape::Box : Footprint::Shape::Circle;
    r.footprint.length = q->real(2);
    r.footprint.width = q->real(3);
    r.builtin = q->int64(4) != 0;
    out.push_back(std::move(r));
  }
  return out;
}

FootprintTable load_footprints(const db::Store& store) {
  FootprintTable t;
  for (auto& r : list_footprints(store)) t[r.type] = r.footprint;
  return t;
}

void set_footprint(const db::Store& store, const std::string& type, const Footprint& f) {
  if (type.empty()) throw Error(Error::Kind::InvalidArgument, "footprint: empty type");
  const double width = f.shape == Footprint::Shape::Circle ? f.length : f.width;
  if (!(f.length > 0) || !(width > 0) || !std::isfinite(f.length) || !std::isfinite(width))
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("footprint of {}: sizes must be positive metres", type));
  auto st = store.prepare(
      "INSERT INTO footprints(type, shape, length, width, builtin) VALUES (?1, ?2, ?3, ?4, 0) "
      "ON CONFLICT(type) DO UPDATE SET shape = ?2, length = ?3, width = ?4, builtin = 0");
  st.bind(1, type).bind(2, shape_name(f.shape)).bind(3, f.length).bind(4, width);
  st.run();
}

size_t import_footprints(const db::Store& store, const std::string& path) {
  const FootprintTable rows = read_footprints(path, {});
  db::Transaction tx(store);
  for (const auto& [type, f] : rows) set_footprint(store, type, f);
  tx.commit();
  return rows.size();
}

}  // namespace placekb::learner
