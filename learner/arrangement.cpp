// The arrangement model's conditional costmap (which seats are left for the next object,
// what is placed there; learner/keepout.cpp samples it). learner/arrangement.h describes
// the model; learner/arrangement_fit.cpp fits it, learner/arrangement_store.cpp keeps it in
// the store.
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
        // learner/gaussian's density: its precision factor gives the Mahalanobis length too.
        const auto t = log_density_term(c.mean, c.cov, c.weight);
        if (!t) continue;
        d2 = std::min(d2, t->u.sq_norm(z.x() - c.mean.x(), z.y() - c.mean.y()));
        lp.push_back((*t)(z.x(), z.y()));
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

}  // namespace placekb::learner
