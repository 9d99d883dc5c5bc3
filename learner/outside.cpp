#include "learner/outside.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "base/error.h"
#include "base/geometry.h"

namespace placekb::learner {

std::set<int64_t> OutsideCheck::pks() const {
  std::set<int64_t> out;
  for (const auto& r : rows)
    if (r.pk) out.insert(r.pk);
  return out;
}

std::optional<double> outside_by(const db::Surface& s, const Footprint& f, double x, double y) {
  const double margin = 0.5 * std::max(f.length, f.width);
  // In the surface's own frame, where its extent is the box +-sx/2 by +-sy/2.
  const Pose2D rel = to_surface_frame({x, y, 0}, s.pose());
  const double dx = std::max(0.0, std::abs(rel.x) - 0.5 * s.sx);
  const double dy = std::max(0.0, std::abs(rel.y) - 0.5 * s.sy);
  const double d = std::hypot(dx, dy);
  if (!(d > margin) && std::isfinite(d)) return std::nullopt;
  return d - margin;
}

namespace {

// Checks one end of a row; surfaces and footprints are looked up once per name.
class Checker {
 public:
  explicit Checker(const db::Store& store)
      : store_(store), footprints_(load_footprints(store)), n_(db::list_surfaces(store).size()) {}
  size_t surfaces() const { return n_; }

  void check(OutsidePlacement base, const std::string& kitchen,
             const std::optional<std::string>& location, std::optional<double> x,
             std::optional<double> y, bool destination, std::vector<OutsidePlacement>& out) {
    if (!n_ || !location || !x || !y) return;
    const auto& s = surface(kitchen, *location);
    if (!s) return;
    auto by = outside_by(*s, footprint_of(footprints_, base.type), *x, *y);
    if (!by) return;
    base.destination = destination;
    base.location = *location;
    base.surface = s->name;
    base.x = *x;
    base.y = *y;
    base.beyond = *by;
    out.push_back(std::move(base));
  }

 private:
  const std::optional<db::Surface>& surface(const std::string& kitchen, const std::string& name) {
    auto key = std::make_pair(kitchen, name);
    auto it = cache_.find(key);
    if (it == cache_.end()) it = cache_.emplace(key, db::find_surface(store_, kitchen, name)).first;
    return it->second;
  }
  const db::Store& store_;
  FootprintTable footprints_;
  size_t n_;
  std::map<std::pair<std::string, std::string>, std::optional<db::Surface>> cache_;
};

void check_row(Checker& c, const db::PlacementRow& r, std::vector<OutsidePlacement>& out) {
  OutsidePlacement base;
  base.pk = r.pk;
  base.source = r.source;
  base.source_row = r.source_row;
  base.episode = r.episode;
  base.type = r.type;
  c.check(base, r.kitchen, r.to.location, r.to.x, r.to.y, true, out);
  c.check(base, r.kitchen, r.from.location, r.from.x, r.from.y, false, out);
}

}  // namespace

OutsideCheck check_outside(const db::Store& store, const std::vector<db::PlacementRow>& rows) {
  Checker c(store);
  OutsideCheck out;
  out.surfaces = c.surfaces();
  if (!out.surfaces) return out;
  for (const auto& r : rows) check_row(c, r, out.rows);
  return out;
}

OutsideCheck check_outside(const db::Store& store) {
  Checker c(store);
  OutsideCheck out;
  out.surfaces = c.surfaces();
  if (!out.surfaces) return out;
  db::PlacementFilter f;
  f.complete_only = true;
  db::for_each_placement(store, f, [&](const db::PlacementRow& r) { check_row(c, r, out.rows); });
  return out;
}

std::string describe_outside(const std::vector<OutsidePlacement>& rows, size_t limit) {
  std::string out;
  for (size_t i = 0; i < rows.size() && i < limit; ++i) {
    const auto& r = rows[i];
    std::string where =
        r.episode.empty()
            ? (r.source_row ? fmt::format("{} line {}", r.source, *r.source_row) : r.source)
            : fmt::format("episode {}", r.episode);
    out += fmt::format(
        "\n  {}: {} {} at ({}, {}) is {:.3f} m outside {} (beyond half its "
        "footprint)",
        where, r.type, r.destination ? "destination" : "storage", r.x, r.y, r.beyond, r.surface);
  }
  if (rows.size() > limit) out += fmt::format("\n  ... and {} more", rows.size() - limit);
  return out;
}

void refuse_outside(const db::Store& store, const std::vector<db::PlacementRow>& rows,
                    const std::string& file) {
  const OutsideCheck c = check_outside(store, rows);
  if (c.rows.empty()) return;
  std::vector<OutsidePlacement> named = c.rows;
  for (auto& r : named) r.source = file;
  throw Error(Error::Kind::InvalidInput,
              fmt::format("{}: {} placement end(s) outside their surface's stored extent (a unit "
                          "slip? the columns are metres); nothing imported:{}",
                          file, named.size(), describe_outside(named)));
}

}  // namespace placekb::learner
