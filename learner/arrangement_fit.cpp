// Fitting the arrangement model of one key (SPEC §8): the seats (learner/seats.cpp), then
// every type's pooled relative mixture (learner/relative_mixture.h), then the offsets of
// each seat-bound type from each anchor type at the same seat.
//
// Offsets (conditioning). For each seat-bound type o and anchor type a, the offset of o
// from a placed a at the same seat, in the seat frame: from pairs in one episode, or, for
// CSV rows (no episodes), o's placements at a seat minus the mean of a there, with the
// covariance that a shift of the whole setting cannot explain. Per-seat means are shrunk
// toward the pooled offset (empirical Bayes). Fewer than kMinPairs pairs: a's class
// stands in.
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <ranges>
#include <set>

#include "base/error.h"
#include "learner/arrangement.h"
#include "learner/parallel.h"
#include "learner/relative_mixture.h"
#include "learner/seats.h"

namespace placekb::learner {

namespace {

using V2 = Eigen::Vector2d;
using M2 = Eigen::Matrix2d;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxK = 5;
constexpr int kMaxOffsetK = 3;
constexpr int kMinPairs = 5;

RelModel to_rel(const relmix::Mix& m, const std::string& type, bool table, int n) {
  RelModel r;
  r.type = type;
  r.table = table;
  r.choice = m.choice;
  r.n = n;
  if (!table) r.seat_weights = m.w;
  for (size_t j = 0; j < m.rel.components.size(); ++j) {
    const Gaussian& g = m.rel.components[j];
    const auto [mu, kappa] = j < m.yaw.size() ? m.yaw[j] : std::pair<double, double>{0, 0};
    r.components.push_back({g.weight, g.mean, g.cov, mu, kappa});
    r.spread += g.weight * std::sqrt(std::max(g.cov.determinant(), 0.0));
  }
  return r;
}

}  // namespace

Arrangement fit_arrangement(const std::vector<ArrangementPoint>& points, const ClassTable& classes,
                            const FootprintTable& fp, std::optional<Box> box_opt,
                            const ArrangementOptions& opt) {
  std::vector<seats::Point> seat_pts;
  std::map<std::string, std::vector<seats::Point>> by;
  Box ext{kInf, kInf, -kInf, -kInf};
  for (size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const seats::Point q{V2(p.x, p.y), p.type, p.yaw, p.episode, i};
    by[p.type].push_back(q);
    const std::string c = class_of(classes, p.type);
    if (c == "dish" || c == "cutlery") seat_pts.push_back(q);
    ext.xmin = std::min(ext.xmin, p.x);
    ext.xmax = std::max(ext.xmax, p.x);
    ext.ymin = std::min(ext.ymin, p.y);
    ext.ymax = std::max(ext.ymax, p.y);
  }
  if (seat_pts.empty())
    throw Error(Error::Kind::InvalidInput, "arrangement: no dish or cutlery placements");
  const Box box = box_opt ? *box_opt : ext;
  const seats::Layout layout = seats::find_seats(seat_pts, box, classes, fp, opt);
  Arrangement A;
  const auto q = seats::smoothed(layout.cnt);
  for (size_t s = 0; s < layout.frames.size(); ++s)
    A.seats.push_back({layout.frames[s].o.x(), layout.frames[s].o.y(), layout.frames[s].th, q[s],
                       static_cast<int>(layout.cnt[s])});
  const std::vector<relmix::Frame>& frames = layout.frames;
  const std::vector<relmix::Frame> table{relmix::Frame{}};

  // With episodes, a placement belongs to the seat of its own episode's place setting:
  // a dish or cutlery piece to the one find_seats gave it, anything else to the seat of
  // the nearest dish or cutlery piece of its episode. Without episodes, make_data finds
  // the seat from the type's placements alone.
  const bool episodic = [&] {
    for (const auto& p : points)
      if (!p.episode) return false;
    return !points.empty();
  }();
  std::map<int64_t, std::vector<size_t>> setting_of;  // episode -> indices into seat_pts
  if (episodic)
    for (size_t i = 0; i < seat_pts.size(); ++i) setting_of[*seat_pts[i].ep].push_back(i);
  std::vector<int> found(points.size(), -1);  // the seat find_seats gave, per point
  for (size_t i = 0; i < seat_pts.size(); ++i) found[seat_pts[i].src] = layout.lab[i];
  auto episode_seat = [&](const seats::Point& p) -> int {
    if (found[p.src] >= 0) return found[p.src];
    auto e = setting_of.find(*p.ep);
    if (e == setting_of.end()) return -1;
    size_t best = e->second.front();
    for (size_t j : e->second)
      if ((seat_pts[j].x - p.x).squaredNorm() < (seat_pts[best].x - p.x).squaredNorm()) best = j;
    return layout.lab[best];
  };
  auto data = [&](const std::vector<seats::Point>& ps, bool shared) {
    std::vector<V2> X;
    std::vector<std::optional<int64_t>> g;
    std::vector<std::optional<double>> y;
    for (const auto& p : ps) X.push_back(p.x), g.push_back(p.ep), y.push_back(p.yaw);
    std::vector<int> seat;
    if (episodic && !shared) {
      for (const auto& p : ps) seat.push_back(episode_seat(p));
      if (std::find(seat.begin(), seat.end(), -1) != seat.end()) seat.clear();
    }
    std::optional<V2> hint;
    if (!shared && !ps.empty())
      if (auto it = layout.offset.find(ps.front().type); it != layout.offset.end())
        hint = it->second;
    // A dish's or cutlery piece's setting is its seat; anything else is only near one, and
    // in a corner the nearest setting may be the neighbour's: EM decides from there.
    const std::string cls = ps.empty() ? "" : class_of(classes, ps.front().type);
    const bool refine = cls != "dish" && cls != "cutlery";
    return relmix::make_data(shared ? table : frames, X, y, g,
                             shared ? std::vector<int>(ps.size(), 0) : seat, hint, refine);
  };
  // Each type's data, in the seats' frames and (shared and unclassified types) in the
  // table's: made once, as the class fits and the type's own fit both start from it.
  std::map<std::pair<std::string, bool>, relmix::Data> type_data;
  {
    std::vector<std::pair<const std::pair<const std::string, std::vector<seats::Point>>*, bool>>
        jobs;
    for (const auto& e : by) {
      const std::string c = class_of(classes, e.first);
      if (c != "shared") jobs.emplace_back(&e, false);
      if (c == "shared" || c == "other") jobs.emplace_back(&e, true);
    }
    std::vector<relmix::Data> made(jobs.size());
    parallel_for(jobs.size(),
                 [&](size_t i) { made[i] = data(jobs[i].first->second, jobs[i].second); });
    for (size_t i = 0; i < jobs.size(); ++i)
      type_data[{jobs[i].first->first, jobs[i].second}] = std::move(made[i]);
  }
  // A class's pooled data: each type's placements at its own seats.
  auto class_data = [&](const std::vector<std::string>& parts, bool shared) {
    relmix::Data all;
    all.frames = shared ? table : frames;
    std::vector<const relmix::Data*> ds;
    size_t n = 0;
    for (const auto& t : parts) ds.push_back(&type_data.at({t, shared})), n += ds.back()->size();
    all.z.resize(static_cast<Eigen::Index>(n), 2);
    Eigen::Index r = 0;
    for (const auto* dp : ds)
      for (const relmix::Data& d = *dp; size_t i : std::views::iota(size_t{0}, d.size())) {
        all.x.push_back(d.x[i]);
        all.seat.push_back(d.seat[i]);
        all.z.row(r++) = d.z.row(static_cast<Eigen::Index>(i));
        all.yaw.push_back(d.yaw[i]);
        all.group.push_back(d.group[i]);
      }
    return all;
  };
  auto qof = [&](bool shared) { return shared ? std::vector<double>{1.0} : q; };

  // class models: the shapes that sparse types borrow
  std::map<std::string, relmix::Mix> class_models;
  std::set<std::string> cls_names;
  for (const auto& [t, _] : by) cls_names.insert(class_of(classes, t));
  cls_names.erase("other");
  {
    // Independent fits (each seeded by opt.seed alone): on both cores, the same models.
    const std::vector<std::string> names(cls_names.begin(), cls_names.end());
    std::vector<std::optional<relmix::Mix>> fits(names.size());
    parallel_for(names.size(), [&](size_t i) {
      const std::string& c = names[i];
      std::vector<std::string> parts;
      size_t n = 0;
      for (const auto& [t, v] : by)
        if (class_of(classes, t) == c) parts.push_back(t), n += v.size();
      if (n < 4) return;
      const bool shared = c == "shared";
      fits[i] = relmix::select(class_data(parts, shared), qof(shared), opt.seed, kMaxK, nullptr);
    });
    for (size_t i = 0; i < names.size(); ++i)
      if (fits[i]) class_models[names[i]] = std::move(*fits[i]);
  }

  // data: what the type's model was fitted on (its seat per placement)
  auto fit_type = [&](const std::string& t, const std::vector<seats::Point>& ps, bool shared,
                      double* score, relmix::Data& d) {
    d = type_data.at({t, shared});
    const std::string c = class_of(classes, t);
    std::optional<GaussianMixture> borrowed;
    if (auto it = class_models.find(c); c != "other" && it != class_models.end())
      borrowed = it->second.rel;
    if (static_cast<int>(ps.size()) < opt.min_own && borrowed) {
      relmix::Mix m = relmix::fit_borrowed(d, qof(shared), *borrowed);
      m.choice = "class " + c;
      if (score) *score = -kInf;
      return m;
    }
    relmix::Mix m =
        relmix::select(d, qof(shared), opt.seed, kMaxK, borrowed ? &*borrowed : nullptr, score);
    if (m.choice == "class") m.choice = "class " + c;
    return m;
  };

  std::map<std::string, relmix::Data> fitted_on;
  {
    struct Fitted {
      bool ok = false, shared = false;
      relmix::Mix m;
      relmix::Data d;
    };
    std::vector<const std::pair<const std::string, std::vector<seats::Point>>*> jobs;
    for (const auto& e : by) jobs.push_back(&e);
    std::vector<Fitted> out(jobs.size());
    parallel_for(jobs.size(), [&](size_t i) {
      const auto& [t, ps] = *jobs[i];
      const std::string c = class_of(classes, t);
      Fitted& f = out[i];
      f.shared = c == "shared";
      if (c == "other") {
        if (ps.size() < 4) return;
        double s0 = -kInf, s1 = -kInf;
        relmix::Data d0, d1;
        relmix::Mix a = fit_type(t, ps, false, &s0, d0), b = fit_type(t, ps, true, &s1, d1);
        f.shared = s1 > s0;
        f.m = f.shared ? std::move(b) : std::move(a);
        f.d = f.shared ? std::move(d1) : std::move(d0);
      } else {
        if (ps.size() < 2) return;
        f.m = fit_type(t, ps, f.shared, nullptr, f.d);
      }
      f.ok = true;
    });
    for (size_t i = 0; i < jobs.size(); ++i) {
      if (!out[i].ok) continue;
      const auto& [t, ps] = *jobs[i];
      A.models[t] = to_rel(out[i].m, t, out[i].shared, static_cast<int>(ps.size()));
      if (!out[i].shared) fitted_on[t] = std::move(out[i].d);
    }
  }

  // the seat of every seat-bound training placement: the one its model was fitted with
  struct At {
    const seats::Point* p;
    V2 z;
  };
  std::vector<std::vector<At>> at(frames.size());
  for (const auto& [t, d] : fitted_on) {
    const auto& ps = by.at(t);
    for (size_t i = 0; i < d.size(); ++i)
      at[static_cast<size_t>(d.seat[i])].push_back(
          {&ps[i], V2(d.z(static_cast<Eigen::Index>(i), 0), d.z(static_cast<Eigen::Index>(i), 1))});
  }

  // offsets of o from anchor a at the same seat
  std::vector<std::string> seat_types;
  for (const auto& [t, rm] : A.models)
    if (!rm.table) seat_types.push_back(t);
  struct OffsetFit {
    std::optional<RelModel> pooled;
    std::vector<std::pair<int, RelModel>> seats;
  };
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const auto& o : seat_types)
    for (const auto& a : seat_types)
      if (a != o) pairs.emplace_back(o, a);
  std::vector<OffsetFit> offsets(pairs.size());
  parallel_for(pairs.size(), [&](size_t job) {
    const std::string& o = pairs[job].first;
    const std::string& a = pairs[job].second;
    OffsetFit& res = offsets[job];
    auto samples = [&](const std::set<std::string>& anchors, std::vector<V2>& D,
                       std::vector<size_t>& seat, std::vector<std::optional<int64_t>>& grp,
                       std::vector<std::optional<double>>& yaw) {
      for (size_t s = 0; s < at.size(); ++s) {
        std::vector<const At*> os, as;
        for (const auto& e : at[s]) {
          if (e.p->type == o) os.push_back(&e);
          if (anchors.count(e.p->type)) as.push_back(&e);
        }
        if (os.empty() || as.empty()) continue;
        // Offset yaws are relative to the seat's facing; the table frame's facing is
        // pi/2, which make_data below subtracts, so it is added back here.
        auto rel_yaw = [&](const At* e) {
          return e->p->yaw ? std::optional<double>(*e->p->yaw - frames[s].th + table[0].th)
                           : std::nullopt;
        };
        if (episodic) {
          for (const At* eo : os)
            for (const At* ea : as)
              if (ea->p->ep == eo->p->ep) {
                D.push_back(eo->z - ea->z);
                seat.push_back(s);
                grp.push_back(eo->p->ep);
                yaw.push_back(rel_yaw(eo));
              }
        } else {
          V2 za = V2::Zero();
          for (const At* ea : as) za += ea->z / static_cast<double>(as.size());
          for (const At* eo : os) {
            D.push_back(eo->z - za);
            seat.push_back(s);
            grp.push_back(std::nullopt);
            yaw.push_back(rel_yaw(eo));
          }
        }
      }
    };
    std::set<std::string> anchors{a};
    std::vector<V2> D;
    std::vector<size_t> seat;
    std::vector<std::optional<int64_t>> grp;
    std::vector<std::optional<double>> yaw;
    samples(anchors, D, seat, grp, yaw);
    std::string src = "type";
    if (D.size() < kMinPairs) {
      anchors.clear();
      for (const auto& t : seat_types)
        if (class_of(classes, t) == class_of(classes, a) && t != o) anchors.insert(t);
      D.clear(), seat.clear(), grp.clear(), yaw.clear();
      samples(anchors, D, seat, grp, yaw);
      src = "class";
    }
    if (D.size() < kMinPairs) return;
    // The offsets as points of their own, in one frame (the identity).
    const relmix::Data od = relmix::make_data(table, D, yaw, grp, std::vector<int>(D.size(), 0));
    relmix::Mix m;
    if (episodic) {
      m = relmix::select(od, {1.0}, opt.seed, kMaxOffsetK, nullptr);
    } else {
      // No episodes: o's placements at a seat minus the anchors' mean there. The
      // covariance is the part of the two within-seat covariances that a shift of the
      // whole setting cannot explain, |V_o - V_a|, plus the smallest floor.
      M2 acc = M2::Zero();
      double wsum = 0;
      for (size_t s = 0; s < at.size(); ++s) {
        std::vector<V2> zo, za;
        for (const auto& e : at[s]) {
          if (e.p->type == o) zo.push_back(e.z);
          if (anchors.count(e.p->type)) za.push_back(e.z);
        }
        if (zo.size() < 2 || za.size() < 2) continue;
        Eigen::SelfAdjointEigenSolver<M2> es(relmix::sample_cov(zo) - relmix::sample_cov(za));
        const double w = static_cast<double>(std::min(zo.size(), za.size()));
        acc += w * es.eigenvectors() * es.eigenvalues().cwiseAbs().asDiagonal() *
               es.eigenvectors().transpose();
        wsum += w;
      }
      const double f = std::end(relmix::kFloors)[-1];  // the smallest floor
      M2 cov = (wsum > 0 ? M2(acc / wsum) : (D.size() > 1 ? relmix::sample_cov(D) : M2::Zero())) +
               f * f * M2::Identity();
      V2 mean = V2::Zero();
      for (const auto& d : D) mean += d / static_cast<double>(D.size());
      m.w = {1.0};
      m.rel.components = {Gaussian{1.0, mean, cov}};
      m.choice = "pseudo-pairs";
    }
    const std::vector<int> lab = relmix::fit_yaws(m, od);
    RelModel pooled = to_rel(m, o, false, static_cast<int>(D.size()));
    pooled.anchor = a;
    pooled.anchor_class = class_of(classes, a);
    pooled.seat_weights.clear();
    if (src == "class") pooled.choice += " (class " + class_of(classes, a) + ")";
    // per-seat shifts, shrunk toward the pooled offset (empirical Bayes)
    std::map<size_t, V2> means;
    std::map<size_t, double> ns;
    std::map<size_t, int> cnt;
    for (size_t i = 0; i < D.size(); ++i) {
      if (!means.count(seat[i])) means[seat[i]] = V2::Zero();  // Eigen does not zero
      means[seat[i]] += D[i] - m.rel.components[static_cast<size_t>(lab[i])].mean;
      cnt[seat[i]]++;
    }
    for (auto& [s, v] : means) {
      v /= cnt[s];
      if (episodic) {
        ns[s] = cnt[s];
      } else {
        int na = 0;
        for (const auto& e : at[s]) na += anchors.count(e.p->type) ? 1 : 0;
        ns[s] = std::min(cnt[s], std::max(na, 1));
      }
    }
    double within = 0;
    for (const auto& c : m.rel.components)
      within += c.cov.trace() / 2 / static_cast<double>(m.rel.components.size());
    double tau2 = 0;
    if (means.size() > 1) {
      double mb = 0, inv = 0;
      for (const auto& [s, v] : means) mb += v.squaredNorm() / 2, inv += 1 / ns[s];
      tau2 = std::max(0.0, mb / means.size() - within * inv / means.size());
    }
    for (const auto& [s, v] : means) {
      const double lam = tau2 > 0 ? ns[s] * tau2 / (ns[s] * tau2 + within) : 0.0;
      RelModel rs = pooled;
      rs.seat = static_cast<int>(s);
      rs.n = cnt[s];
      for (auto& c : rs.components) c.mean += lam * v;
      res.seats.emplace_back(static_cast<int>(s), std::move(rs));
    }
    res.pooled = std::move(pooled);
  });
  for (size_t job = 0; job < pairs.size(); ++job) {
    const auto& [o, a] = pairs[job];
    if (!offsets[job].pooled) continue;
    for (auto& [s, rs] : offsets[job].seats) A.seat_offsets[{o, a, s}] = std::move(rs);
    A.pooled_offsets[{o, a}] = std::move(*offsets[job].pooled);
  }
  return A;
}

}  // namespace placekb::learner
