#include "learner/seats.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <set>

#include "learner/vonmises.h"

namespace placekb::learner::seats {

namespace {

using V2 = Eigen::Vector2d;
using M2 = Eigen::Matrix2d;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Settings closer than this to a group's centre may join it (the spread of one seat's
// settings is a few centimetres; seats are half a metre apart).
constexpr double kGroupRadius = 0.12;

bool share_episode(const std::vector<int64_t>& a, const std::vector<int64_t>& b) {
  // Both sorted.
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] == b[j]) return true;
    (a[i] < b[j]) ? ++i : ++j;
  }
  return false;
}

// Average linkage (UPGMA, Lance-Williams update) of items with sizes; clusters sharing an
// episode never merge. Each row caches its nearest allowed partner: a merge can only make
// distances to the merged cluster larger than the smaller of the two it replaces, so only
// the rows whose partner was merged are searched again. Returns the partitions with at
// most kmax clusters, from the most clusters down.
std::vector<std::vector<int>> average_linkage(const std::vector<V2>& Y,
                                              const std::vector<double>& size,
                                              std::vector<std::vector<int64_t>> ep, int kmax) {
  const size_t n = Y.size();
  std::vector<double> D(n * n, 0);
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b) D[a * n + b] = (Y[a] - Y[b]).norm();
  std::vector<std::vector<size_t>> members(n);
  std::vector<double> sz = size;
  std::vector<bool> alive(n, true);
  for (size_t i = 0; i < n; ++i) members[i] = {i};
  std::vector<size_t> nn(n, n);
  std::vector<double> nd(n, kInf);
  auto search = [&](size_t a) {
    nn[a] = n;
    nd[a] = kInf;
    for (size_t b = 0; b < n; ++b) {
      if (b == a || !alive[b] || D[a * n + b] >= nd[a]) continue;
      if (share_episode(ep[a], ep[b])) continue;
      nd[a] = D[a * n + b];
      nn[a] = b;
    }
  };
  for (size_t a = 0; a < n; ++a) search(a);
  auto labels = [&] {
    std::vector<int> lab(n);
    int c = 0;
    for (size_t a = 0; a < n; ++a) {
      if (!alive[a]) continue;
      for (size_t i : members[a]) lab[i] = c;
      ++c;
    }
    return lab;
  };
  std::vector<std::vector<int>> parts;
  if (static_cast<int>(n) <= kmax) parts.push_back(labels());
  for (size_t left = n; left > 1; --left) {
    // The closest allowed pair; ties to the lowest (a, b), as a full scan in that order.
    size_t ba = n;
    for (size_t a = 0; a < n; ++a)
      if (alive[a] && nn[a] < n && (ba == n || nd[a] < nd[ba])) ba = a;
    if (ba == n) break;  // every remaining pair shares an episode
    size_t bb = nn[ba];
    if (bb < ba) std::swap(ba, bb);
    const double na = sz[ba], nb = sz[bb];
    for (size_t c = 0; c < n; ++c) {
      if (!alive[c] || c == ba || c == bb) continue;
      D[ba * n + c] = D[c * n + ba] = (na * D[ba * n + c] + nb * D[bb * n + c]) / (na + nb);
    }
    members[ba].insert(members[ba].end(), members[bb].begin(), members[bb].end());
    std::vector<int64_t> merged;
    std::set_union(ep[ba].begin(), ep[ba].end(), ep[bb].begin(), ep[bb].end(),
                   std::back_inserter(merged));
    ep[ba] = std::move(merged);
    sz[ba] = na + nb;
    alive[bb] = false;
    for (size_t c = 0; c < n; ++c)
      if (alive[c] && (c == ba || nn[c] == ba || nn[c] == bb)) search(c);
    if (static_cast<int>(left - 1) <= kmax) parts.push_back(labels());
  }
  return parts;
}

// The points' types as indices in name order, and which are dishes: computed once for all
// the candidate cuts (string keys in the least squares below cost more than its arithmetic).
struct Types {
  std::vector<std::string> name;  // sorted
  std::vector<int> of;            // per point
  std::vector<bool> dish;         // per type
  std::vector<int> n;             // points per type
};

Types index_types(const std::vector<Point>& P, const ClassTable& classes) {
  Types T;
  std::map<std::string, int> id;
  for (const auto& p : P) id.emplace(p.type, 0);
  for (auto& [t, i] : id) {
    i = static_cast<int>(T.name.size());
    T.name.push_back(t);
    T.dish.push_back(class_of(classes, t) == "dish");
  }
  T.n.assign(T.name.size(), 0);
  for (const auto& p : P) {
    T.of.push_back(id.at(p.type));
    T.n[static_cast<size_t>(T.of.back())]++;
  }
  return T;
}

// Origins o_c and per-type seat-frame means m_t minimising sum |R_c (x - o_c) - m_t|^2;
// gauge: the dish class's weighted mean offset is 0.
Layout seats_from_labels(const std::vector<Point>& P, const Types& T, const std::vector<int>& lab,
                         const Box& box) {
  Layout f;
  const int C = *std::max_element(lab.begin(), lab.end()) + 1;
  const size_t CC = static_cast<size_t>(C), NT = T.name.size();
  f.frames.resize(CC);
  f.cnt.assign(CC, 0);
  f.lab = lab;
  std::vector<V2> sum(CC, V2::Zero()), dsum(CC, V2::Zero());
  std::vector<int> dn(CC, 0);
  auto type_of = [&](size_t i) { return static_cast<size_t>(T.of[i]); };
  for (size_t i = 0; i < P.size(); ++i) {
    const size_t c = static_cast<size_t>(lab[i]);
    sum[c] += P[i].x;
    f.cnt[c] += 1;
    if (T.dish[type_of(i)]) dsum[c] += P[i].x, ++dn[c];
  }
  std::vector<M2> R(CC);
  for (size_t c = 0; c < CC; ++c) {
    f.frames[c].th = facing_from_box(box, sum[c] / f.cnt[c]);
    f.frames[c].o = dn[c] ? V2(dsum[c] / dn[c]) : V2(sum[c] / f.cnt[c]);
    R[c] = seat_rotation(f.frames[c].th);
  }
  std::vector<size_t> dts;  // the gauge's types: the dishes, else all
  for (size_t t = 0; t < NT; ++t)
    if (T.dish[t]) dts.push_back(t);
  if (dts.empty())
    for (size_t t = 0; t < NT; ++t) dts.push_back(t);
  // The alternation on sufficient statistics: with S_tc the sum and n_tc the count of type
  // t's points at seat c, m_t = sum_c R_c (S_tc - n_tc o_c) / n_t and
  // o_c = (S_c - R_c^T sum_t n_tc m_t) / n_c, so an iteration costs T x C, not n.
  std::vector<V2> S(NT * CC, V2::Zero());
  std::vector<double> ntc(NT * CC, 0);
  for (size_t i = 0; i < P.size(); ++i) {
    const size_t k = type_of(i) * CC + static_cast<size_t>(lab[i]);
    S[k] += P[i].x;
    ntc[k] += 1;
  }
  std::vector<V2> m(NT);
  for (int it = 0; it < 100; ++it) {
    for (size_t t = 0; t < NT; ++t) {
      V2 a = V2::Zero();
      for (size_t c = 0; c < CC; ++c)
        if (ntc[t * CC + c] > 0) a += R[c] * (S[t * CC + c] - ntc[t * CC + c] * f.frames[c].o);
      m[t] = a / T.n[t];
    }
    V2 g = V2::Zero();
    double wt = 0;
    for (size_t t : dts) g += T.n[t] * m[t], wt += T.n[t];
    g /= wt;
    for (auto& v : m) v -= g;
    double moved = 0;
    for (size_t c = 0; c < CC; ++c) {
      V2 b = V2::Zero();
      for (size_t t = 0; t < NT; ++t) b += ntc[t * CC + c] * m[t];
      const V2 o = (sum[c] - R[c].transpose() * b) / f.cnt[c];
      moved = std::max(moved, (o - f.frames[c].o).lpNorm<Eigen::Infinity>());
      f.frames[c].o = o;
    }
    if (moved < 1e-12) break;  // a picometre: converged
  }
  for (size_t t = 0; t < NT; ++t) f.offset[T.name[t]] = m[t];
  std::vector<std::vector<double>> rel(NT);
  for (size_t i = 0; i < P.size(); ++i)
    if (P[i].yaw) rel[type_of(i)].push_back(*P[i].yaw - f.frames[static_cast<size_t>(lab[i])].th);
  for (size_t t = 0; t < NT; ++t)
    f.ryaw[T.name[t]] =
        rel[t].empty() ? std::nullopt : std::optional<double>(circular_mean(rel[t]));
  return f;
}

// Whether the mean place settings of two different seats overlap.
bool settings_collide(const Layout& f, const FootprintTable& fp) {
  struct Item {
    size_t s;
    Footprint f;
    Pose p;
  };
  std::vector<Item> items;
  for (size_t s = 0; s < f.frames.size(); ++s) {
    const M2 R = seat_rotation(f.frames[s].th);
    for (const auto& [t, z] : f.offset) {
      const V2 x = f.frames[s].o + R.transpose() * z;
      const auto& ry = f.ryaw.at(t);
      Footprint ft = footprint_of(fp, t);
      if (!ry) ft = without_yaw(ft);
      items.push_back({s, ft, {x.x(), x.y(), ry ? f.frames[s].th + *ry : 0.0}});
    }
  }
  for (size_t a = 0; a < items.size(); ++a)
    for (size_t b = a + 1; b < items.size(); ++b)
      if (items[a].s != items[b].s &&
          footprints_overlap(items[a].f, items[a].p, items[b].f, items[b].p))
        return true;
  return false;
}

// Held-out log likelihood of the dish and cutlery placements under the pooled relative
// model with these seats (each type one relative Gaussian, 1 cm floor).
double seat_cv_score(const std::vector<Point>& P, const Layout& f, uint64_t seed) {
  const auto q = smoothed(f.cnt);
  std::map<std::string, std::vector<size_t>> by;
  for (size_t i = 0; i < P.size(); ++i) by[P[i].type].push_back(i);
  relmix::HeldOut tot;
  for (const auto& [t, idx] : by) {
    if (idx.size() < 4) continue;
    std::vector<V2> X;
    std::vector<std::optional<int64_t>> g;
    std::vector<std::optional<double>> y;
    std::vector<int> seat;
    for (size_t i : idx) X.push_back(P[i].x), g.push_back(P[i].ep), y.push_back(P[i].yaw);
    for (size_t i : idx) seat.push_back(f.lab[i]);
    const auto h = relmix::cv_single(relmix::make_data(f.frames, X, y, g, seat), q, 0.01, seed);
    tot.sum += h.sum;
    tot.n += h.n;
  }
  return tot.n ? tot.sum / static_cast<double>(tot.n) : -kInf;
}

// Within each episode, dishes whose footprints overlap are one setting; each cutlery piece
// joins the nearest dish of its episode. Setting id per point.
std::vector<int> episode_instances(const std::vector<Point>& P, const ClassTable& classes,
                                   const FootprintTable& fp) {
  std::vector<int> inst(P.size(), -1);
  int nid = 0;
  std::map<int64_t, std::vector<size_t>> byep;
  for (size_t i = 0; i < P.size(); ++i) byep[*P[i].ep].push_back(i);
  for (const auto& [e, idx] : byep) {
    std::vector<size_t> dishes;
    for (size_t i : idx)
      if (class_of(classes, P[i].type) == "dish") dishes.push_back(i);
    std::map<size_t, size_t> par;
    for (size_t d : dishes) par[d] = d;
    std::function<size_t(size_t)> find = [&](size_t a) { return par[a] == a ? a : find(par[a]); };
    for (size_t a = 0; a < dishes.size(); ++a)
      for (size_t b = a + 1; b < dishes.size(); ++b) {
        const Point &pa = P[dishes[a]], &pb = P[dishes[b]];
        if (footprints_overlap(without_yaw(footprint_of(fp, pa.type)), {pa.x.x(), pa.x.y(), 0},
                               without_yaw(footprint_of(fp, pb.type)), {pb.x.x(), pb.x.y(), 0}))
          par[find(dishes[a])] = find(dishes[b]);
      }
    std::map<size_t, int> roots;
    for (size_t d : dishes) {
      const size_t r = find(d);
      if (!roots.count(r)) roots[r] = nid++;
      inst[d] = roots[r];
    }
    for (size_t i : idx) {
      if (inst[i] >= 0) continue;
      if (dishes.empty()) {
        inst[i] = nid++;
        continue;
      }
      size_t j = dishes[0];
      for (size_t d : dishes)
        if ((P[d].x - P[i].x).squaredNorm() < (P[j].x - P[i].x).squaredNorm()) j = d;
      inst[i] = inst[j];
    }
  }
  return inst;
}

// Settings merged into groups of nearby settings from different episodes, in setting
// order (the first group within kGroupRadius without the setting's episode takes it).
// Group id per setting.
std::vector<int> group_settings(const std::vector<V2>& Y,
                                const std::vector<std::optional<int64_t>>& eps,
                                std::vector<V2>& centre, std::vector<double>& size,
                                std::vector<std::vector<int64_t>>& ep) {
  std::vector<int> gid(Y.size());
  std::vector<std::set<int64_t>> eset;
  for (size_t i = 0; i < Y.size(); ++i) {
    int pick = -1;
    for (size_t g = 0; g < centre.size(); ++g) {
      if ((centre[g] - Y[i]).norm() > kGroupRadius) continue;
      if (eps[i] && eset[g].count(*eps[i])) continue;
      pick = static_cast<int>(g);
      break;
    }
    if (pick < 0) {
      pick = static_cast<int>(centre.size());
      centre.push_back(V2::Zero());
      size.push_back(0);
      eset.emplace_back();
    }
    const size_t g = static_cast<size_t>(pick);
    centre[g] = (centre[g] * size[g] + Y[i]) / (size[g] + 1);
    size[g] += 1;
    if (eps[i]) eset[g].insert(*eps[i]);
    gid[i] = pick;
  }
  for (const auto& s : eset) ep.emplace_back(s.begin(), s.end());
  return gid;
}

}  // namespace

std::vector<double> smoothed(const std::vector<double>& cnt) {
  std::vector<double> q(cnt.size());
  double s = 0;
  for (size_t i = 0; i < cnt.size(); ++i) s += q[i] = cnt[i] + 1;
  for (auto& v : q) v /= s;
  return q;
}

Layout find_seats(const std::vector<Point>& P, const Box& box, const ClassTable& classes,
                  const FootprintTable& fp, const ArrangementOptions& opt) {
  bool episodic = true;
  for (const auto& p : P) episodic = episodic && p.ep.has_value();
  std::vector<std::vector<int>> cands;
  const int kmax = opt.max_seats;
  if (episodic) {
    const auto inst = episode_instances(P, classes, fp);
    const int ni = *std::max_element(inst.begin(), inst.end()) + 1;
    std::vector<V2> Y(static_cast<size_t>(ni), V2::Zero());
    std::vector<std::optional<int64_t>> eps(static_cast<size_t>(ni));
    {
      std::vector<V2> ds(Y.size(), V2::Zero()), as(Y.size(), V2::Zero());
      std::vector<int> dn(Y.size(), 0), an(Y.size(), 0);
      for (size_t i = 0; i < P.size(); ++i) {
        const size_t j = static_cast<size_t>(inst[i]);
        as[j] += P[i].x, ++an[j];
        if (class_of(classes, P[i].type) == "dish") ds[j] += P[i].x, ++dn[j];
        eps[j] = P[i].ep;
      }
      for (size_t j = 0; j < Y.size(); ++j) Y[j] = dn[j] ? V2(ds[j] / dn[j]) : V2(as[j] / an[j]);
    }
    std::vector<V2> centre;
    std::vector<double> size;
    std::vector<std::vector<int64_t>> ep;
    std::vector<int> gid(Y.size());
    if (Y.size() > kMaxLinked) {
      gid = group_settings(Y, eps, centre, size, ep);
    } else {
      for (size_t j = 0; j < Y.size(); ++j) {
        gid[j] = static_cast<int>(j);
        centre.push_back(Y[j]);
        size.push_back(1);
        ep.push_back(eps[j] ? std::vector<int64_t>{*eps[j]} : std::vector<int64_t>{});
      }
    }
    for (const auto& plab : average_linkage(centre, size, std::move(ep), kmax)) {
      std::vector<int> lab(P.size());
      for (size_t i = 0; i < P.size(); ++i)
        lab[i] = plab[static_cast<size_t>(gid[static_cast<size_t>(inst[i])])];
      cands.push_back(std::move(lab));
    }
  } else {
    std::vector<V2> X;
    for (const auto& p : P) X.push_back(p.x);
    const int kcap = std::max(1, std::min(kmax, static_cast<int>(P.size()) / 4));
    cands = average_linkage(X, std::vector<double>(X.size(), 1.0),
                            std::vector<std::vector<int64_t>>(X.size()), kcap);
  }
  const Types T = index_types(P, classes);
  double best = -kInf;
  Layout res;
  for (const auto& lab : cands) {
    Layout f = seats_from_labels(P, T, lab, box);
    if (f.frames.size() > 1 && settings_collide(f, fp)) continue;
    const double sc = seat_cv_score(P, f, opt.seed);
    if (sc > best || res.lab.empty()) {
      best = sc;
      res = std::move(f);
    }
  }
  if (res.lab.empty())  // every candidate collided: one seat
    res = seats_from_labels(P, T, std::vector<int>(P.size(), 0), box);
  return res;
}

}  // namespace placekb::learner::seats
