#include "db/surfaces.h"

#include <fmt/format.h>

#include <cmath>

namespace placekb::db {

namespace {

constexpr std::string_view kColumns = "kitchen, name, x, y, z, qx, qy, qz, qw, sx, sy, sz";

Surface read_row(const Statement& st) {
  Surface s;
  s.kitchen = st.text(0);
  s.name = st.text(1);
  s.x = st.real(2);
  s.y = st.real(3);
  s.z = st.real(4);
  s.qx = st.real(5);
  s.qy = st.real(6);
  s.qz = st.real(7);
  s.qw = st.real(8);
  s.sx = st.real(9);
  s.sy = st.real(10);
  s.sz = st.real(11);
  return s;
}

std::optional<Surface> row(const Store& store, std::string_view kitchen, std::string_view name) {
  static const std::string sql =
      fmt::format("SELECT {} FROM surfaces WHERE kitchen = ?1 AND name = ?2", kColumns);
  auto st = store.cached(sql);
  st->bind_all(kitchen, name);
  if (!st->step()) return std::nullopt;
  return read_row(*st);
}

}  // namespace

Pose2D Surface::pose() const {
  return {x, y, yaw_from_quaternion(qx, qy, qz, qw)};
}

Box Surface::extent() const {
  const double yaw = pose().yaw;
  const double hx = sx / 2, hy = sy / 2;
  const double c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
  const double ex = c * hx + s * hy, ey = s * hx + c * hy;
  return {x - ex, y - ey, x + ex, y + ey};
}

void put_surface(const Store& store, const Surface& s) {
  auto st = store.cached(
      "INSERT INTO surfaces(kitchen, name, x, y, z, qx, qy, qz, qw, sx, sy, sz) "
      "VALUES (?,?,?,?,?,?,?,?,?,?,?,?) ON CONFLICT(kitchen, name) DO UPDATE SET "
      "x=excluded.x, y=excluded.y, z=excluded.z, qx=excluded.qx, qy=excluded.qy, "
      "qz=excluded.qz, qw=excluded.qw, sx=excluded.sx, sy=excluded.sy, sz=excluded.sz");
  st->bind_all(s.kitchen, s.name, s.x, s.y, s.z, s.qx, s.qy, s.qz, s.qw, s.sx, s.sy, s.sz);
  st->run();
}

void set_surface(const Store& store, const std::string& kitchen, const std::string& name, double x,
                 double y, double z, double yaw, double sx, double sy, double sz) {
  if (kitchen.empty() || name.empty())
    throw Error(Error::Kind::InvalidArgument, "surface kitchen and name must not be empty");
  if (!(sx > 0) || !(sy > 0) || !(sz >= 0))
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("surface size must be positive, not {} x {} x {}", sx, sy, sz));
  put_surface(store,
              {kitchen, name, x, y, z, 0.0, 0.0, std::sin(yaw / 2), std::cos(yaw / 2), sx, sy, sz});
}

std::optional<Surface> find_surface(const Store& store, std::string_view kitchen,
                                    std::string_view name, std::optional<std::string_view> cls) {
  if (auto s = row(store, kitchen, name)) return s;
  if (cls)
    if (auto s = row(store, kitchen, *cls)) return s;
  const auto us = name.rfind('_');
  if (us != std::string_view::npos && us > 0) return row(store, kitchen, name.substr(0, us));
  return std::nullopt;
}

std::optional<Box> surface_extent(const Store& store, std::string_view kitchen,
                                  std::string_view name) {
  auto s = find_surface(store, kitchen, name);
  return s ? std::optional<Box>(s->extent()) : std::nullopt;
}

std::optional<Pose2D> surface_pose(const Store& store, std::string_view kitchen,
                                   std::string_view name, std::optional<std::string_view> cls) {
  auto s = find_surface(store, kitchen, name, cls);
  return s ? std::optional<Pose2D>(s->pose()) : std::nullopt;
}

std::vector<Surface> list_surfaces(const Store& store) {
  auto st = store.prepare(fmt::format("SELECT {} FROM surfaces ORDER BY kitchen, name", kColumns));
  std::vector<Surface> out;
  while (st.step()) out.push_back(read_row(st));
  return out;
}

}  // namespace placekb::db
