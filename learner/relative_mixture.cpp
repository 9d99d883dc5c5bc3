#include "learner/relative_mixture.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "learner/arrangement.h"
#include "learner/gaussian.h"
#include "learner/kmeans.h"
#include "learner/sampling.h"
#include "learner/vonmises.h"

namespace placekb::learner::relmix {

namespace {

using V2 = Eigen::Vector2d;
using M2 = Eigen::Matrix2d;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kUnscored = -50.0;  // a point no fold scored (too few training points)
constexpr double kMinLog = -1e6;     // one far point must not decide the choice alone

std::vector<size_t> permutation(size_t m, Sampler& rng) {
  std::vector<size_t> p(m);
  std::iota(p.begin(), p.end(), 0);
  for (size_t i = m; i > 1; --i) std::swap(p[i - 1], p[static_cast<size_t>(rng.uniform() * i) % i]);
  return p;
}

// The distinct groups when every point has one, else empty.
std::vector<int64_t> all_groups(const Data& d) {
  std::set<int64_t> u;
  for (const auto& g : d.group) {
    if (!g) return {};
    u.insert(*g);
  }
  return {u.begin(), u.end()};
}

// log p(x) at many points, with the per-(seat, component) constants computed once.
class Scorer {
 public:
  Scorer(const Mix& m, const std::vector<Frame>& frames) {
    for (size_t s = 0; s < frames.size(); ++s) {
      const double w = s < m.w.size() ? m.w[s] : 0.0;
      if (!(w > 0)) continue;
      for (const auto& g : m.rel.components) {
        if (!(g.weight > 0)) continue;
        auto t = log_density_term(g.mean, g.cov, g.weight * w);
        if (t) terms_.push_back({seat_rotation(frames[s].th), frames[s].o, *t});
      }
    }
  }
  double operator()(const V2& x) const {
    vals_.resize(terms_.size());
    for (size_t i = 0; i < terms_.size(); ++i) {
      const V2 z = terms_[i].r * (x - terms_[i].o);
      vals_[i] = terms_[i].t(z.x(), z.y());
    }
    return log_sum_exp(vals_);
  }

 private:
  struct Term {
    M2 r;
    V2 o;
    LogDensityTerm t;
  };
  std::vector<Term> terms_;
  mutable std::vector<double> vals_;
};

// Whether some component's covariance has an eigenvalue at the floor (m).
bool floor_binds(const GaussianMixture& g, double floor) {
  const double f2 = floor * floor;
  for (const auto& c : g.components) {
    const double a = c.cov(0, 0), d = c.cov(1, 1), b = c.cov(0, 1);
    const double lmin = 0.5 * (a + d) - std::hypot(0.5 * (a - d), b);
    if (lmin <= f2 * (1 + 1e-6)) return true;
  }
  return false;
}

// The mixtures of k components for floors kFloors[0..upto], each EM warm-started from the
// one before (the first from k-means).
std::vector<Mix> fit_chain(const Data& d, const std::vector<double>& q, int k, size_t upto,
                           uint64_t seed) {
  KMeansOptions ko;
  ko.n_init = 3;
  ko.seed = seed;
  // One cluster needs no k-means: every label is 0.
  const std::vector<int> start = k == 1 ? std::vector<int>(d.size(), 0) : kmeans(d.z, k, ko).labels;
  std::vector<Mix> out;
  const std::vector<double> w = seat_weights(d, q);
  GmmOptions go;
  go.tol = kTol;
  go.final_pass = false;
  for (size_t f = 0; f <= upto; ++f) {
    go.var_floor = kFloors[f] * kFloors[f];
    Mix m;
    m.w = w;
    if (f > 0 && !floor_binds(out.back().rel, kFloors[f - 1])) {
      // The larger floor held no eigenvalue down, so a smaller one changes no M-step:
      // EM from that fit stays where it is.
      m.rel = out.back().rel;
    } else {
      m.rel = (f == 0 ? fit_gmm(d.z, start, k, go) : fit_gmm(d.z, out.back().rel, go)).mixture;
    }
    m.choice = fmt::format("k={} floor={}", k, kFloors[f]);
    out.push_back(std::move(m));
  }
  return out;
}

// At most kSelectMax points for the model choice: whole groups in a seeded order, else rows.
std::vector<size_t> selection_subset(const Data& d, uint64_t seed) {
  std::vector<size_t> idx;
  Sampler rng(seed ^ 0x5e1ec7ull);
  const auto groups = all_groups(d);
  if (groups.size() >= 2) {
    std::map<int64_t, std::vector<size_t>> by;
    for (size_t i = 0; i < d.size(); ++i) by[*d.group[i]].push_back(i);
    for (size_t g : permutation(groups.size(), rng)) {
      const auto& v = by[groups[g]];
      idx.insert(idx.end(), v.begin(), v.end());
      if (idx.size() >= kSelectMax) break;
    }
  } else {
    const auto p = permutation(d.size(), rng);
    idx.assign(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(kSelectMax));
  }
  std::sort(idx.begin(), idx.end());
  return idx;
}

// The most probable seat of each placement under EM over (seat, component): placement i
// in seat s's frame is row i S + s of one weighted mixture fit, weighted by P(s | i) =
// w_s p(z_is) / sum_t w_t p(z_it); a few components with a 2 cm floor, started from
// `seat`.
std::vector<int> soft_seats(const std::vector<Frame>& frames, const std::vector<M2>& R,
                            const std::vector<V2>& x, std::vector<int> seat) {
  const size_t n = x.size(), S = frames.size();
  const int k = std::clamp(static_cast<int>(n) / 8, 1, 3);
  Points zall(static_cast<Eigen::Index>(n * S), 2), z(static_cast<Eigen::Index>(n), 2);
  for (size_t i = 0; i < n; ++i)
    for (size_t s = 0; s < S; ++s)
      zall.row(static_cast<Eigen::Index>(i * S + s)) = (R[s] * (x[i] - frames[s].o)).transpose();
  std::vector<double> p(n * S, 0.0), w(S, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const size_t s = static_cast<size_t>(seat[i]);
    z.row(static_cast<Eigen::Index>(i)) = zall.row(static_cast<Eigen::Index>(i * S + s));
    p[i * S + s] = 1;
    w[s] += 1.0 / static_cast<double>(n);
  }
  GmmOptions go;
  go.var_floor = 0.02 * 0.02;
  go.final_pass = false;
  GaussianMixture g = fit_gmm(z, k, go).mixture;
  go.max_iter = 1;  // one M-step per round: the rounds are the EM iterations
  double prev = -kInf;
  for (int it = 0; it < 100; ++it) {
    const std::vector<double> L = score_samples(g, zall);
    double ll = 0;
    std::vector<double> ws(S, 0.0), lw(S, -kInf);
    for (size_t s = 0; s < S; ++s)
      if (w[s] > 0) lw[s] = std::log(w[s]);
    for (size_t i = 0; i < n; ++i) {
      double mx = -kInf;
      for (size_t s = 0; s < S; ++s) mx = std::max(mx, w[s] > 0 ? lw[s] + L[i * S + s] : -kInf);
      double sum = 0;
      for (size_t s = 0; s < S; ++s) {
        const double v = w[s] > 0 ? std::exp(lw[s] + L[i * S + s] - mx) : 0.0;
        p[i * S + s] = v;
        sum += v;
      }
      for (size_t s = 0; s < S; ++s) ws[s] += p[i * S + s] /= sum;
      ll += mx + std::log(sum);
    }
    ll /= static_cast<double>(n);
    for (size_t s = 0; s < S; ++s) w[s] = ws[s] / static_cast<double>(n);
    if (std::abs(ll - prev) < kTol) break;
    prev = ll;
    g = fit_gmm(zall, g, p, go).mixture;
  }
  for (size_t i = 0; i < n; ++i) {
    size_t best = 0;
    for (size_t s = 1; s < S; ++s)
      if (p[i * S + s] > p[i * S + best]) best = s;
    seat[i] = static_cast<int>(best);
  }
  return seat;
}

}  // namespace

Data make_data(const std::vector<Frame>& frames, const std::vector<V2>& x,
               const std::vector<std::optional<double>>& yaw,
               const std::vector<std::optional<int64_t>>& group, std::vector<int> seat,
               std::optional<V2> hint, bool refine) {
  Data d;
  d.frames = frames;
  d.x = x;
  d.group = group;
  const size_t n = x.size(), S = frames.size();
  std::vector<M2> R(S);
  for (size_t s = 0; s < S; ++s) R[s] = seat_rotation(frames[s].th);
  auto rel = [&](size_t i, size_t s) -> V2 { return R[s] * (x[i] - frames[s].o); };
  if (seat.size() != n) {
    seat.assign(n, 0);
    V2 m = hint.value_or(V2::Zero());
    for (int round = 0; round < 10 && S > 1; ++round) {
      bool changed = false;
      for (size_t i = 0; i < n; ++i) {
        size_t best = 0;
        double bd = kInf;
        for (size_t s = 0; s < S; ++s) {
          const double dd = (rel(i, s) - m).squaredNorm();
          if (dd < bd) bd = dd, best = s;
        }
        changed = changed || round == 0 || static_cast<size_t>(seat[i]) != best;
        seat[i] = static_cast<int>(best);
      }
      if (!changed) break;
      V2 sum = V2::Zero();
      for (size_t i = 0; i < n; ++i) sum += rel(i, static_cast<size_t>(seat[i]));
      if (n) m = sum / static_cast<double>(n);
    }
    // The mean offset cannot tell two modes apart (a cup left or right of the plate):
    // where seats are close, a placement may sit nearer the mean in a neighbour's frame.
    // EM over (seat, component) then decides: every placement in every seat's frame,
    // weighted by the probability that it belongs to that seat, and each placement ends
    // at its most probable seat.
    if (S > 1 && n >= 8) seat = soft_seats(frames, R, x, seat);
  } else if (refine && S > 1 && n >= 8) {
    seat = soft_seats(frames, R, x, seat);
  }
  d.seat = std::move(seat);
  d.z.resize(static_cast<Eigen::Index>(n), 2);
  d.yaw.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t s = static_cast<size_t>(d.seat[i]);
    d.z.row(static_cast<Eigen::Index>(i)) = rel(i, s).transpose();
    if (i < yaw.size() && yaw[i]) d.yaw[i] = *yaw[i] - frames[s].th;
  }
  return d;
}

std::vector<int> fit_yaws(Mix& m, const Data& d) {
  m.yaw.assign(m.rel.components.size(), {0.0, 0.0});
  if (d.size() == 0) return {};
  const std::vector<int> lab = predict(m.rel, d.z);
  std::vector<std::vector<double>> angles(m.rel.components.size());
  for (size_t i = 0; i < d.size(); ++i)
    if (d.yaw[i]) angles[static_cast<size_t>(lab[i])].push_back(*d.yaw[i]);
  for (size_t j = 0; j < angles.size(); ++j) {
    if (angles[j].empty()) continue;
    const VonMises v = fit_von_mises(angles[j]);
    m.yaw[j] = {v.mu, std::min(v.kappa, kMaxKappa)};
  }
  return lab;
}

Data subset(const Data& d, const std::vector<size_t>& idx) {
  Data out;
  out.frames = d.frames;
  out.z.resize(static_cast<Eigen::Index>(idx.size()), 2);
  for (size_t j = 0; j < idx.size(); ++j) {
    const size_t i = idx[j];
    out.x.push_back(d.x[i]);
    out.seat.push_back(d.seat[i]);
    out.z.row(static_cast<Eigen::Index>(j)) = d.z.row(static_cast<Eigen::Index>(i));
    out.yaw.push_back(d.yaw[i]);
    out.group.push_back(d.group[i]);
  }
  return out;
}

double log_density(const Mix& m, const std::vector<Frame>& frames, const V2& x) {
  return Scorer(m, frames)(x);
}

std::vector<double> seat_weights(const Data& d, const std::vector<double>& q) {
  std::vector<double> w(d.frames.size(), 0.0);
  for (int s : d.seat) w[static_cast<size_t>(s)] += 1;
  const double n = static_cast<double>(d.size());
  for (size_t s = 0; s < w.size(); ++s) w[s] = (w[s] + (s < q.size() ? q[s] : 0.0)) / (n + 1.0);
  return w;
}

std::vector<int> folds(const Data& d, int nfold, uint64_t seed) {
  Sampler rng(seed);
  const size_t n = d.size();
  std::vector<int> fold(n);
  const auto groups = all_groups(d);
  if (groups.size() >= 2) {
    const auto p = permutation(groups.size(), rng);
    const int m = std::min<int>(nfold, static_cast<int>(groups.size()));
    std::map<int64_t, int> gid;
    for (size_t i = 0; i < groups.size(); ++i) gid[groups[i]] = static_cast<int>(p[i]) % m;
    for (size_t i = 0; i < n; ++i) fold[i] = gid[*d.group[i]];
    return fold;
  }
  const auto p = permutation(n, rng);
  for (size_t i = 0; i < n; ++i) fold[p[i]] = static_cast<int>(i) % nfold;
  return fold;
}

Mix fit_single(const Data& d, const std::vector<double>& q, double floor) {
  GmmOptions go;
  go.var_floor = floor * floor;
  go.max_iter = 1;  // one component: the first M-step is the maximum-likelihood fit
  go.final_pass = false;
  const std::vector<int> zeros(d.size(), 0);
  Mix m;
  m.w = seat_weights(d, q);
  m.rel = fit_gmm(d.z, zeros, 1, go).mixture;
  m.choice = fmt::format("k=1 floor={}", floor);
  return m;
}

HeldOut cv_single(const Data& d, const std::vector<double>& q, double floor, uint64_t seed) {
  const auto fold = folds(d, kFolds, seed);
  const int nf = d.size() ? *std::max_element(fold.begin(), fold.end()) + 1 : 0;
  HeldOut h;
  for (int f = 0; f < nf; ++f) {
    std::vector<size_t> tr, te;
    for (size_t i = 0; i < d.size(); ++i) (fold[i] == f ? te : tr).push_back(i);
    if (tr.size() < 2 || te.empty()) continue;
    const Mix m = fit_single(subset(d, tr), q, floor);
    const Scorer score(m, d.frames);
    for (size_t i : te) h.sum += std::max(score(d.x[i]), kMinLog), ++h.n;
  }
  return h;
}

Mix fit_borrowed(const Data& d, const std::vector<double>& q, const GaussianMixture& shape) {
  GmmOptions go;
  go.weights_only = true;
  Mix m;
  m.w = seat_weights(d, q);
  m.rel = fit_gmm(d.z, shape, go).mixture;
  m.choice = "class";
  fit_yaws(m, d);
  return m;
}

Mix select(const Data& d, const std::vector<double>& q, uint64_t seed, int kmax,
           const GaussianMixture* borrowed, double* best_score) {
  Data sub;
  if (d.size() > kSelectMax) sub = subset(d, selection_subset(d, seed));
  const Data& sel = d.size() > kSelectMax ? sub : d;
  const size_t n = sel.size();
  const std::vector<int> fold = folds(sel, kFolds, seed);
  kmax = std::max(1, std::min(kmax, static_cast<int>(n) / 8));
  constexpr size_t kNF = std::size(kFloors);
  struct Cand {
    bool borrow;
    int k;
    size_t floor;  // index into kFloors
  };
  std::vector<Cand> cands;
  if (borrowed) cands.push_back({true, 0, 0});  // the simplest first
  for (int k = 1; k <= kmax; ++k)
    for (size_t f = 0; f < kNF; ++f) cands.push_back({false, k, f});
  std::vector<std::vector<double>> lls(cands.size(), std::vector<double>(n, kUnscored));
  const int nf = n ? *std::max_element(fold.begin(), fold.end()) + 1 : 0;
  struct Fold {
    std::vector<size_t> te;
    Data train;
  };
  std::vector<Fold> fs;
  for (int f = 0; f < nf; ++f) {
    std::vector<size_t> tr, te;
    for (size_t i = 0; i < n; ++i) (fold[i] == f ? te : tr).push_back(i);
    if (tr.size() < 2 || te.empty()) continue;
    fs.push_back({std::move(te), subset(sel, tr)});
  }
  auto score = [&](size_t c, const Mix& m, const std::vector<size_t>& te) {
    const Scorer s(m, sel.frames);
    for (size_t i : te) lls[c][i] = std::max(s(sel.x[i]), kMinLog);
  };
  auto mean_of = [&](size_t c) {
    return std::accumulate(lls[c].begin(), lls[c].end(), 0.0) / static_cast<double>(n);
  };
  size_t c0 = 0;
  if (borrowed) {
    for (const Fold& f : fs) {
      GmmOptions go;
      go.weights_only = true;
      go.final_pass = false;
      Mix m;
      m.w = seat_weights(f.train, q);
      m.rel = fit_gmm(f.train.z, *borrowed, go).mixture;
      score(0, m, f.te);
    }
    c0 = 1;
  }
  // k grows while it helps: once a k scores no better than every smaller one, larger k
  // (more components on the same data) are not fitted; they stay unscored and lose.
  double best_below = -kInf;
  for (int k = 1; k <= kmax; ++k) {
    const size_t c = c0 + static_cast<size_t>(k - 1) * kNF;
    for (const Fold& f : fs) {
      if (static_cast<size_t>(k) > f.train.size()) continue;
      const auto chain = fit_chain(f.train, q, k, kNF - 1, seed);
      for (size_t j = 0; j < chain.size(); ++j) score(c + j, chain[j], f.te);
    }
    double best_k = -kInf;
    for (size_t j = 0; j < kNF; ++j) best_k = std::max(best_k, mean_of(c + j));
    if (k > 1 && best_k <= best_below) {
      for (size_t r = c + kNF; r < cands.size(); ++r)
        std::fill(lls[r].begin(), lls[r].end(), 10 * kMinLog);
      break;
    }
    best_below = std::max(best_below, best_k);
  }
  std::vector<double> means;
  for (const auto& ll : lls) means.push_back(std::accumulate(ll.begin(), ll.end(), 0.0) / n);
  const size_t top =
      static_cast<size_t>(std::max_element(means.begin(), means.end()) - means.begin());
  size_t pick = top;
  for (size_t c = 0; c < cands.size(); ++c) {
    double md = 0, sd = 0;
    for (size_t i = 0; i < n; ++i) md += lls[c][i] - lls[top][i];
    md /= n;
    for (size_t i = 0; i < n; ++i) {
      const double dv = lls[c][i] - lls[top][i] - md;
      sd += dv * dv;
    }
    sd = n > 1 ? std::sqrt(sd / (n - 1)) : 0;
    // 1e-9 nats: a candidate whose fit is the best one (extra components that duplicate
    // others) differs from it by rounding only, and the simpler must win.
    if (md >= -sd / std::sqrt(static_cast<double>(n)) - 1e-9) {
      pick = c;
      break;
    }
  }
  if (best_score) *best_score = means[top];
  const Cand& ch = cands[pick];
  if (ch.borrow) return fit_borrowed(d, q, *borrowed);
  Mix m = std::move(fit_chain(d, q, ch.k, ch.floor, seed).back());
  fit_yaws(m, d);
  return m;
}

M2 sample_cov(const std::vector<V2>& pts) {
  V2 m = V2::Zero();
  for (const auto& p : pts) m += p;
  m /= static_cast<double>(pts.size());
  M2 c = M2::Zero();
  for (const auto& p : pts) c += (p - m) * (p - m).transpose();
  return c / static_cast<double>(pts.size() - 1);
}

}  // namespace placekb::learner::relmix
