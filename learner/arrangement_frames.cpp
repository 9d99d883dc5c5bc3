// The arrangement model's frames (a seat's right and forward axes, the facing across the
// table's nearest edge), its placement classes by name, and its density with nothing
// placed. learner/arrangement.h describes the model.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "db/aliases.h"
#include "learner/arrangement.h"
#include "learner/relative_mixture.h"

namespace placekb::learner {

namespace {
using V2 = Eigen::Vector2d;
using M2 = Eigen::Matrix2d;
constexpr double kPi = std::numbers::pi;
}  // namespace

Eigen::Matrix2d seat_rotation(double facing) {
  M2 r;
  r << std::sin(facing), -std::cos(facing), std::cos(facing), std::sin(facing);
  return r;
}
Eigen::Vector2d to_seat_frame(const Seat& s, const Eigen::Vector2d& p) {
  return seat_rotation(s.facing) * (p - V2(s.x, s.y));
}
Eigen::Vector2d from_seat_frame(const Seat& s, const Eigen::Vector2d& z) {
  return V2(s.x, s.y) + seat_rotation(s.facing).transpose() * z;
}
double facing_from_box(const Box& b, const Eigen::Vector2d& p) {
  const std::pair<double, double> d[] = {{p.x() - b.xmin, 0.0},
                                         {b.xmax - p.x(), kPi},
                                         {p.y() - b.ymin, kPi / 2},
                                         {b.ymax - p.y(), -kPi / 2}};
  size_t best = 0;
  for (size_t i = 1; i < 4; ++i)
    if (d[i].first < d[best].first) best = i;
  return d[best].second;
}

std::string class_of(const ClassTable& t, const std::string& type) {
  if (auto it = t.find(type); it != t.end()) return it->second;
  // A type no table names (another kitchen's Bowl, TeaSpoon, Mug) by the words of its
  // name, so that seats are learned from its dishes and cutlery without a table row.
  static const std::pair<const char*, std::vector<const char*>> kWords[] = {
      {"dish", {"bowl", "plate", "dish", "saucer"}},
      {"cutlery",
       {"spoon", "teaspoon", "tablespoon", "fork", "knife", "cutlery", "chopstick", "chopsticks"}},
      {"drink", {"cup", "mug", "glass", "beaker", "tumbler", "teacup"}},
      {"shared", {"milk",  "juice",  "cereal",  "cereals", "muesli", "cornflakes", "bottle",
                  "jar",   "carton", "sugar",   "salt",    "pepper", "butter",     "jam",
                  "honey", "bread",  "nutella", "nougat",  "teapot", "pitcher",    "jug"}},
  };
  for (const auto& [cls, words] : kWords)
    for (const char* w : words)
      if (db::type_has_word(type, w)) return cls;
  return "other";
}

const RelModel* Arrangement::model(const std::string& type) const {
  auto it = models.find(type);
  return it == models.end() ? nullptr : &it->second;
}
const RelModel* Arrangement::offset(const std::string& o, const std::string& a, int s) const {
  if (auto it = seat_offsets.find({o, a, s}); it != seat_offsets.end()) return &it->second;
  if (auto it = pooled_offsets.find({o, a}); it != pooled_offsets.end()) return &it->second;
  return nullptr;
}

double arrangement_log_density(const Arrangement& a, const std::string& type,
                               const Eigen::Vector2d& p) {
  const RelModel* rm = a.model(type);
  if (!rm) return -std::numeric_limits<double>::infinity();
  std::vector<relmix::Frame> fr;
  if (rm->table) {
    fr.push_back(relmix::Frame{});
  } else {
    for (const auto& s : a.seats) fr.push_back({V2(s.x, s.y), s.facing});
  }
  relmix::Mix m;
  m.w = rm->table ? std::vector<double>{1.0} : rm->seat_weights;
  if (m.w.size() != fr.size()) m.w.assign(fr.size(), 1.0 / std::max<size_t>(fr.size(), 1));
  for (const auto& c : rm->components) m.rel.components.push_back({c.weight, c.mean, c.cov});
  return relmix::log_density(m, fr, p);
}

}  // namespace placekb::learner
