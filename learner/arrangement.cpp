// The arrangement model's conditional costmap (which seats are left for the next object,
// what is placed there) and keep-out sampling. learner/arrangement.h describes the model;
// learner/arrangement_fit.cpp fits it, learner/arrangement_store.cpp keeps it in the store.
#include "learner/arrangement.h"

#include "db/aliases.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include "base/error.h"
#include "learner/gaussian.h"

namespace placekb::learner {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
// chi^2 with 2 degrees of freedom at 1 - 1e-3: a placed object farther (Mahalanobis) from
// every component at every seat is explained by no seat.
constexpr double kChi2Explained = 13.82;

using V2 = Eigen::Vector2d;
using M2 = Eigen::Matrix2d;

double log_gauss(const V2& z, const V2& mu, const M2& c) {
  const double dx = z.x() - mu.x(), dy = z.y() - mu.y();
  const double a = c(0, 0), b = c(0, 1), d = c(1, 1);
  const double det = a * d - b * b;
  if (!(det > 0)) return -kInf;
  const double q = (d * dx * dx - 2 * b * dx * dy + a * dy * dy) / det;
  return -0.5 * q - 0.5 * std::log(det) - std::log(2 * kPi);
}

double mahalanobis2(const V2& z, const V2& mu, const M2& c) {
  const double dx = z.x() - mu.x(), dy = z.y() - mu.y();
  const double a = c(0, 0), b = c(0, 1), d = c(1, 1);
  const double det = a * d - b * b;
  if (!(det > 0)) return kInf;
  return (d * dx * dx - 2 * b * dx * dy + a * dy * dy) / det;
}

double lse(const std::vector<double>& a) {
  return log_sum_exp(std::span<const double>(a.data(), a.size()));
}

int anchor_rank(const std::string& cls) {
  if (cls == "dish") return 0;
  if (cls == "cutlery") return 1;
  if (cls == "drink") return 2;
  return 9;
}

// Nearest position (same yaw) at which f overlaps no keep-out object; nullopt when none
// within 40 cm.
std::optional<V2> nearest_free(const Footprint& f, const Pose& p, const std::vector<Keepout>& ko) {
  if (!overlaps_keepout(f, p, ko)) return V2(p.x, p.y);
  for (int r = 1; r < 200; ++r) {
    const double rad = 0.002 * r;
    for (int a = 0; a < 72; ++a) {
      const double ang = 2 * kPi * a / 72;
      const Pose q{p.x + rad * std::cos(ang), p.y + rad * std::sin(ang), p.yaw};
      if (!overlaps_keepout(f, q, ko)) return V2(q.x, q.y);
    }
  }
  return std::nullopt;
}

}  // namespace

// ---- the conditional query ----------------------------------------------------------------

bool overlaps_keepout(const Footprint& f, const Pose& p, const std::vector<Keepout>& ko) {
  for (const auto& k : ko) {
    const Footprint other = k.yaw ? k.footprint : without_yaw(k.footprint);
    if (footprints_overlap(f, p, other, {k.x, k.y, k.yaw.value_or(0.0)})) return true;
  }
  return false;
}

ArrangementCostmap arrangement_costmap(const Arrangement& a, const std::string& o,
                                       const std::vector<PlacedPose>& placed,
                                       const FootprintTable& fp) {
  ArrangementCostmap cm;
  cm.type = o;
  cm.footprint = footprint_of(fp, o);
  for (const auto& p : placed) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || (p.yaw && !std::isfinite(*p.yaw)))
      throw Error(Error::Kind::InvalidArgument, "placed: coordinates must be finite");
    cm.keepout.push_back({p.type, p.x, p.y, p.yaw, footprint_of(fp, p.type)});
  }
  const RelModel* rm = a.model(o);
  if (!rm) throw Error(Error::Kind::NotFound, fmt::format("no arrangement model for {}", o));
  const size_t S = a.seats.size();
  // which seat explains each placed object
  std::vector<std::vector<const PlacedPose*>> occ(S);
  for (const auto& p : placed) {
    const RelModel* pm = a.model(p.type);
    if (!pm) {
      cm.ignored.push_back(p);
      continue;
    }
    const size_t nfr = pm->table ? 1 : S;
    int best = -1;
    double bs = -kInf;
    for (size_t s = 0; s < nfr; ++s) {
      V2 z(p.x, p.y);
      if (!pm->table) z = to_seat_frame(a.seats[s], z);
      double d2 = kInf;
      std::vector<double> lp;
      for (const auto& c : pm->components) {
        d2 = std::min(d2, mahalanobis2(z, c.mean, c.cov));
        lp.push_back(std::log(c.weight) + log_gauss(z, c.mean, c.cov));
      }
      const double l = lse(lp);
      if (d2 <= kChi2Explained && l > bs) best = static_cast<int>(s), bs = l;
    }
    if (best < 0) {
      cm.ignored.push_back(p);
      continue;
    }
    cm.explained.push_back({p, pm->table ? -1 : best});
    if (!pm->table) occ[static_cast<size_t>(best)].push_back(&p);
  }
  auto add = [&](double w, const V2& mean, const M2& cov, double yaw_mu, double kappa, int seat,
                 const std::string& anchor = {}) {
    Component c;
    c.index = static_cast<int>(cm.components.size());
    c.weight = w;
    c.mean = mean;
    c.cov = 0.5 * (cov + cov.transpose());
    c.yaw_mu = wrap_angle(yaw_mu);
    c.yaw_kappa = kappa;
    cm.components.push_back(c);
    cm.seat_of.push_back(seat);
    cm.anchor_of.push_back(anchor);
  };
  if (rm->table) {
    cm.rule = "table";
    for (const auto& c : rm->components)
      add(c.weight, c.mean, c.cov, c.yaw_mu + kPi / 2, c.yaw_kappa, -1);
  } else {
    std::vector<size_t> started, empty;
    for (size_t s = 0; s < S; ++s) {
      bool has_o = false;
      for (const auto* p : occ[s]) has_o = has_o || p->type == o;
      if (!occ[s].empty() && !has_o) started.push_back(s);
      if (occ[s].empty()) empty.push_back(s);
    }
    const auto& cand = started.empty() ? empty : started;
    cm.rule = !started.empty() ? "started" : (empty.empty() ? "full" : "empty seats");
    for (size_t s : cand) {
      const Seat& seat = a.seats[s];
      const M2 R = seat_rotation(seat.facing);
      const double ws = s < rm->seat_weights.size() ? rm->seat_weights[s] : 1.0 / S;
      // the most informative anchor: by class (dish, cutlery, drink, other), then spread
      const RelModel* best = nullptr;
      const PlacedPose* anchor = nullptr;
      std::pair<int, double> bk{100, kInf};
      for (const auto* p : occ[s]) {
        const RelModel* om = a.offset(o, p->type, static_cast<int>(s));
        if (!om) continue;
        const std::pair<int, double> key{anchor_rank(om->anchor_class), om->spread};
        if (key < bk) bk = key, best = om, anchor = p;
      }
      if (!best) {
        for (const auto& c : rm->components)
          add(ws * c.weight, from_seat_frame(seat, c.mean), R.transpose() * c.cov * R,
              seat.facing + c.yaw_mu, c.yaw_kappa, static_cast<int>(s));
      } else {
        const V2 xa(anchor->x, anchor->y);
        for (const auto& c : best->components)
          add(ws * c.weight, xa + R.transpose() * c.mean, R.transpose() * c.cov * R,
              seat.facing + c.yaw_mu, c.yaw_kappa, static_cast<int>(s), anchor->type);
      }
    }
  }
  // move each mean out of the keep-out (nearest free position at its yaw)
  if (!cm.keepout.empty()) {
    for (auto& c : cm.components) {
      const Footprint f = c.yaw_kappa > 0 ? cm.footprint : without_yaw(cm.footprint);
      if (auto q = nearest_free(f, {c.mean.x(), c.mean.y(), c.yaw_mu}, cm.keepout)) c.mean = *q;
    }
  }
  double sum = 0;
  for (const auto& c : cm.components) sum += c.weight;
  if (sum > 0)
    for (auto& c : cm.components) c.weight /= sum;
  return cm;
}

std::vector<Component> sharpened(const std::vector<Component>& components) {
  if (components.empty()) return {};
  const double b = kSharpen;
  std::vector<Component> sharp = components;
  std::vector<double> lw;
  for (const auto& c : components) {
    const double det = c.cov.determinant();
    lw.push_back(c.weight > 0 && det > 0 ? b * std::log(c.weight) + 0.5 * (1 - b) * std::log(det)
                                         : -kInf);
  }
  const double mx = *std::max_element(lw.begin(), lw.end());
  if (!std::isfinite(mx)) return {};
  double sum = 0;
  for (size_t j = 0; j < sharp.size(); ++j) {
    sharp[j].weight = std::exp(lw[j] - mx);
    sum += sharp[j].weight;
    sharp[j].cov = components[j].cov / b;
    sharp[j].yaw_kappa = components[j].yaw_kappa * b;
  }
  for (auto& c : sharp) c.weight /= sum;
  return sharp;
}

std::optional<Pose> sample_avoiding_sharpened(const std::vector<Component>& sharp,
                                              const Footprint& self,
                                              const std::vector<Keepout>& keepout, Sampler& sampler,
                                              int* component) {
  if (sharp.empty()) return std::nullopt;
  for (int t = 0; t < kMaxTries; ++t) {
    Pose p = sampler.sample(sharp);
    if (overlaps_keepout(self, p, keepout)) continue;
    if (component) {
      int best = 0;
      double bv = -kInf;
      for (size_t j = 0; j < sharp.size(); ++j) {
        const double v =
            std::log(sharp[j].weight) + log_gauss(V2(p.x, p.y), sharp[j].mean, sharp[j].cov);
        if (v > bv) bv = v, best = static_cast<int>(j);
      }
      *component = best;
    }
    return p;
  }
  return std::nullopt;
}

std::optional<Pose> sample_avoiding(const std::vector<Component>& components, const Footprint& self,
                                    const std::vector<Keepout>& keepout, Sampler& sampler,
                                    int* component) {
  return sample_avoiding_sharpened(sharpened(components), self, keepout, sampler, component);
}

int dominant_component(const std::vector<Component>& components, const Eigen::Vector2d& p) {
  int best = -1;
  double bv = -kInf;
  for (size_t j = 0; j < components.size(); ++j) {
    const auto& c = components[j];
    if (!(c.weight > 0)) continue;
    const double v = std::log(c.weight) + log_gauss(p, c.mean, c.cov);
    if (v > bv || best < 0) bv = v, best = static_cast<int>(j);
  }
  return best;
}

bool in_keepout(const std::vector<Component>& components, const Footprint& self,
                const std::vector<Keepout>& keepout, double x, double y) {
  if (keepout.empty()) return false;
  const int j = dominant_component(components, V2(x, y));
  const bool yawed = j >= 0 && components[static_cast<size_t>(j)].yaw_kappa > 0;
  const Footprint f = yawed ? self : without_yaw(self);
  return overlaps_keepout(f, {x, y, yawed ? components[static_cast<size_t>(j)].yaw_mu : 0.0},
                          keepout);
}

void mask_grid(Grid& g, const std::vector<Component>& components, const Footprint& self,
               const std::vector<Keepout>& keepout) {
  if (keepout.empty()) return;
  // Only cells near a keep-out object can overlap it: test those.
  double reach = std::max(self.length, self.width);
  for (const auto& k : keepout)
    reach = std::max(reach, std::hypot(k.footprint.length, k.footprint.width));
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      double& v = g.values[static_cast<size_t>(r) * g.cols + c];
      if (v == 0) continue;
      const V2 p = g.centre(r, c);
      bool near = false;
      for (const auto& k : keepout) near = near || std::hypot(p.x() - k.x, p.y() - k.y) < reach;
      if (near && in_keepout(components, self, keepout, p.x(), p.y())) v = 0;
    }
}

}  // namespace placekb::learner
