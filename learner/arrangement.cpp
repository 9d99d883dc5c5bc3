// The arrangement model: fitting (seats, pooled relative mixtures, offsets), its density,
// the conditional costmap and keep-out sampling. learner/arrangement.h describes the
// model; learner/arrangement_store.cpp keeps it in the store.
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
constexpr double kFloors[] = {0.005, 0.01, 0.02, 0.04};  // candidate sd floors (m)
constexpr int kFolds = 5;
constexpr int kMaxK = 5;
constexpr int kMinPairs = 5;
// chi^2 with 2 degrees of freedom at 1 - 1e-3: a placed object farther (Mahalanobis) from
// every component at every seat is explained by no seat.
constexpr double kChi2Explained = 13.82;

using V2 = Eigen::Vector2d;
using M2 = Eigen::Matrix2d;
using Frames = std::vector<std::vector<V2>>;  // [seat][point]

struct Frame {
  V2 o = V2::Zero();
  double th = kPi / 2;
};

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

M2 floor_cov(const M2& c, double f2) {
  Eigen::SelfAdjointEigenSolver<M2> es(0.5 * (c + c.transpose()));
  V2 w = es.eigenvalues().cwiseMax(f2);
  return es.eigenvectors() * w.asDiagonal() * es.eigenvectors().transpose();
}

double lse(const std::vector<double>& a) {
  return log_sum_exp(std::span<const double>(a.data(), a.size()));
}

Frames frames_of(const std::vector<V2>& X, const std::vector<Frame>& fr) {
  Frames Z(fr.size(), std::vector<V2>(X.size()));
  for (size_t s = 0; s < fr.size(); ++s) {
    const M2 R = seat_rotation(fr[s].th);
    for (size_t i = 0; i < X.size(); ++i) Z[s][i] = R * (X[i] - fr[s].o);
  }
  return Z;
}

Frames subset(const Frames& Z, const std::vector<size_t>& idx) {
  Frames out(Z.size());
  for (size_t s = 0; s < Z.size(); ++s)
    for (size_t i : idx) out[s].push_back(Z[s][i]);
  return out;
}

// ---- the pooled relative mixture ------------------------------------------------------

struct Mix {
  std::vector<double> w;  // per frame
  std::vector<double> pi;
  std::vector<V2> mu;
  std::vector<M2> cov;
  std::vector<std::pair<double, double>> yaw;  // (mu, kappa) relative to facing
  std::string choice;

  // (S, n, k) log w_s + log pi_k + log N
  void comp_logp(const Frames& Z, std::vector<double>& L) const {
    const size_t S = Z.size(), n = S ? Z[0].size() : 0, k = pi.size();
    L.assign(S * n * k, -kInf);
    for (size_t s = 0; s < S; ++s) {
      const double lw = w[s] > 0 ? std::log(w[s]) : -kInf;
      for (size_t j = 0; j < k; ++j) {
        const double lp = std::log(pi[j]) + lw;
        for (size_t i = 0; i < n; ++i)
          L[(i * S + s) * k + j] = lp + log_gauss(Z[s][i], mu[j], cov[j]);
      }
    }
  }
  std::vector<double> logpdf(const Frames& Z) const {
    const size_t S = Z.size(), n = S ? Z[0].size() : 0, k = pi.size();
    std::vector<double> L;
    comp_logp(Z, L);
    std::vector<double> out(n);
    for (size_t i = 0; i < n; ++i)
      out[i] = log_sum_exp(std::span<const double>(L.data() + i * S * k, S * k));
    return out;
  }
};

std::vector<int> kmeanspp(const std::vector<V2>& Z, int k, Sampler& rng, int iters = 30) {
  const size_t n = Z.size();
  std::vector<V2> c;
  c.push_back(Z[static_cast<size_t>(rng.uniform() * n) % n]);
  for (int j = 1; j < k; ++j) {
    std::vector<double> d2(n);
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
      double m = kInf;
      for (const auto& ci : c) m = std::min(m, (Z[i] - ci).squaredNorm());
      d2[i] = m;
      sum += m;
    }
    size_t pick = static_cast<size_t>(rng.uniform() * n) % n;
    if (sum > 0) {
      double u = rng.uniform() * sum, acc = 0;
      for (size_t i = 0; i < n; ++i) {
        acc += d2[i];
        if (acc >= u) {
          pick = i;
          break;
        }
      }
    }
    c.push_back(Z[pick]);
  }
  std::vector<int> lab(n, 0);
  for (int it = 0; it < iters; ++it) {
    for (size_t i = 0; i < n; ++i) {
      double best = kInf;
      for (int j = 0; j < k; ++j) {
        const double d = (Z[i] - c[static_cast<size_t>(j)]).squaredNorm();
        if (d < best) {
          best = d;
          lab[i] = j;
        }
      }
    }
    for (int j = 0; j < k; ++j) {
      V2 s = V2::Zero();
      int m = 0;
      for (size_t i = 0; i < n; ++i)
        if (lab[i] == j) s += Z[i], ++m;
      if (m) c[static_cast<size_t>(j)] = s / m;
    }
  }
  return lab;
}

M2 sample_cov(const std::vector<V2>& pts) {  // ddof = 1
  V2 m = V2::Zero();
  for (const auto& p : pts) m += p;
  m /= static_cast<double>(pts.size());
  M2 c = M2::Zero();
  for (const auto& p : pts) c += (p - m) * (p - m).transpose();
  return c / static_cast<double>(pts.size() - 1);
}

std::pair<double, double> vm_fit(const std::vector<std::pair<double, double>>& wa) {
  double C = 0, S = 0, W = 0;
  for (const auto& [w, a] : wa) {
    C += w * std::cos(a);
    S += w * std::sin(a);
    W += w;
  }
  if (W < 1e-9) return {0.0, 0.0};
  const double R = std::min(std::hypot(C, S) / W, 0.9999);
  return {std::atan2(S, C), R * (2 - R * R) / (1 - R * R)};  // Banerjee et al.
}

struct Fixed {
  std::vector<V2> mu;
  std::vector<M2> cov;
  std::vector<double> pi;
};

// EM. Z [S][n]; q the prior seat distribution (pseudo-count alpha); f2 the eigenvalue
// floor. With `fixed`, only the weights are fitted (the class's shape is borrowed).
// yaws/ths: when given, per component von Mises of (yaw - facing_s).
Mix fit_mix(const Frames& Z, int k, double f2, const std::vector<double>& q, double alpha,
            Sampler& rng, int n_init = 3, const Fixed* fixed = nullptr,
            const std::vector<std::optional<double>>* yaws = nullptr,
            const std::vector<double>* ths = nullptr) {
  const size_t S = Z.size(), n = Z[0].size();
  Mix best;
  double best_ll = -kInf;
  std::vector<double> bestR;
  const int inits = fixed ? 1 : n_init;
  for (int trial = 0; trial < inits; ++trial) {
    Mix m;
    if (!fixed) {
      std::vector<V2> Z0(n);
      for (size_t i = 0; i < n; ++i) {
        size_t s0 = 0;
        for (size_t s = 1; s < S; ++s)
          if (Z[s][i].squaredNorm() < Z[s0][i].squaredNorm()) s0 = s;
        Z0[i] = Z[s0][i];
      }
      std::vector<int> lab = k > 1 ? kmeanspp(Z0, k, rng) : std::vector<int>(n, 0);
      for (int j = 0; j < k; ++j) {
        std::vector<V2> mem;
        for (size_t i = 0; i < n; ++i)
          if (lab[i] == j) mem.push_back(Z0[i]);
        V2 mu = mem.empty() ? Z0[static_cast<size_t>(rng.uniform() * n) % n] : V2::Zero();
        for (const auto& p : mem) mu += p / static_cast<double>(mem.size());
        m.mu.push_back(mu);
        m.cov.push_back(floor_cov(mem.size() > 2 ? sample_cov(mem) : M2::Identity() * 0.01, f2));
        m.pi.push_back(std::max(static_cast<double>(mem.size()) / n, 1e-3));
      }
      const double ps = std::accumulate(m.pi.begin(), m.pi.end(), 0.0);
      for (auto& p : m.pi) p /= ps;
    } else {
      m.mu = fixed->mu;
      m.cov = fixed->cov;
      k = static_cast<int>(m.mu.size());
      m.pi.assign(static_cast<size_t>(k), 1.0 / k);
    }
    m.w = q;
    const size_t K = static_cast<size_t>(k);
    double prev = -kInf, ll = -kInf;
    std::vector<double> L, R(S * n * K);
    for (int it = 0; it < 100; ++it) {
      m.comp_logp(Z, L);
      ll = 0;
      for (size_t i = 0; i < n; ++i) {
        const double tot = log_sum_exp(std::span<const double>(L.data() + i * S * K, S * K));
        ll += tot;
        for (size_t t = 0; t < S * K; ++t) R[i * S * K + t] = std::exp(L[i * S * K + t] - tot);
      }
      ll /= static_cast<double>(n);
      std::vector<double> Ns(S, 0), Nk(K, 0);
      for (size_t i = 0; i < n; ++i)
        for (size_t s = 0; s < S; ++s)
          for (size_t j = 0; j < K; ++j) {
            const double r = R[(i * S + s) * K + j];
            Ns[s] += r;
            Nk[j] += r;
          }
      for (size_t s = 0; s < S; ++s) m.w[s] = (Ns[s] + alpha * q[s]) / (n + alpha);
      if (!fixed) {
        double ps = 0;
        for (size_t j = 0; j < K; ++j) ps += m.pi[j] = std::max(Nk[j] / n, 1e-6);
        for (auto& p : m.pi) p /= ps;
        for (size_t j = 0; j < K; ++j) {
          double sw = 0;
          V2 mu = V2::Zero();
          for (size_t i = 0; i < n; ++i)
            for (size_t s = 0; s < S; ++s) {
              const double r = R[(i * S + s) * K + j];
              sw += r;
              mu += r * Z[s][i];
            }
          if (sw < 1e-8) continue;
          mu /= sw;
          M2 C = M2::Zero();
          for (size_t i = 0; i < n; ++i)
            for (size_t s = 0; s < S; ++s) {
              const V2 d = Z[s][i] - mu;
              C += R[(i * S + s) * K + j] * d * d.transpose();
            }
          m.mu[j] = mu;
          m.cov[j] = floor_cov(C / sw, f2);
        }
      } else {
        for (size_t j = 0; j < K; ++j) m.pi[j] = (Nk[j] + fixed->pi[j]) / (n + 1.0);
      }
      if (ll - prev < 1e-4) break;
      prev = ll;
    }
    if (ll > best_ll || trial == 0) {
      best_ll = ll;
      best = m;
      bestR = R;
    }
  }
  if (yaws && ths) {
    const size_t K = best.pi.size();
    for (size_t j = 0; j < K; ++j) {
      std::vector<std::pair<double, double>> wa;
      for (size_t i = 0; i < n; ++i) {
        if (!(*yaws)[i]) continue;
        for (size_t s = 0; s < S; ++s)
          wa.push_back({bestR[(i * S + s) * K + j], *(*yaws)[i] - (*ths)[s]});
      }
      best.yaw.push_back(vm_fit(wa));
    }
  } else {
    best.yaw.assign(best.pi.size(), {0.0, 0.0});
  }
  return best;
}

// Fold per item: by groups (episodes) when there are at least two, else shuffled rows.
std::vector<int> cv_folds(size_t n, const std::vector<std::optional<int64_t>>* groups, int nfold,
                          Sampler& rng) {
  auto perm = [&](size_t m) {
    std::vector<size_t> p(m);
    std::iota(p.begin(), p.end(), 0);
    for (size_t i = m; i > 1; --i)
      std::swap(p[i - 1], p[static_cast<size_t>(rng.uniform() * i) % i]);
    return p;
  };
  std::vector<int> fold(n);
  if (groups) {
    std::set<int64_t> ug;
    bool all = true;
    for (const auto& g : *groups) {
      if (g)
        ug.insert(*g);
      else
        all = false;
    }
    if (all && ug.size() >= 2) {
      std::vector<int64_t> u(ug.begin(), ug.end());
      auto p = perm(u.size());
      const int m = std::min<int>(nfold, static_cast<int>(u.size()));
      std::map<int64_t, int> gid;
      for (size_t i = 0; i < u.size(); ++i) gid[u[i]] = static_cast<int>(p[i]) % m;
      for (size_t i = 0; i < n; ++i) fold[i] = gid[*(*groups)[i]];
      return fold;
    }
  }
  auto p = perm(n);
  for (size_t i = 0; i < n; ++i) fold[p[i]] = static_cast<int>(i) % nfold;
  return fold;
}

struct Candidate {
  bool borrow = false;
  int k = 1;
  double floor = 0.01;
};

Mix fit_candidate(const Candidate& c, const Frames& Z, const std::vector<double>& q, Sampler& rng,
                  const Fixed* borrowed, const std::vector<std::optional<double>>* yaws = nullptr,
                  const std::vector<double>* ths = nullptr) {
  Mix m = c.borrow ? fit_mix(Z, 0, 0, q, 1.0, rng, 1, borrowed, yaws, ths)
                   : fit_mix(Z, c.k, c.floor * c.floor, q, 1.0, rng, 3, nullptr, yaws, ths);
  m.choice = c.borrow ? "class" : fmt::format("k={} floor={}", c.k, c.floor);
  return m;
}

// (k, floor) -- or the borrowed class shape -- by held-out log-likelihood, the simplest
// candidate within one standard error of the best. best_score: the best mean held-out ll.
Mix select_mix(const Frames& Z, const std::vector<double>& q,
               const std::vector<std::optional<int64_t>>* groups, uint64_t seed, int kmax,
               const Fixed* borrowed, const std::vector<std::optional<double>>* yaws,
               const std::vector<double>* ths, double* best_score = nullptr) {
  const size_t n = Z[0].size();
  Sampler rng(seed);
  const std::vector<int> fold = cv_folds(n, groups, kFolds, rng);
  kmax = std::max(1, std::min(kmax, static_cast<int>(n) / 8));
  std::vector<Candidate> cands;
  if (borrowed) cands.push_back({true, 0, 0});  // simplest first
  for (int k = 1; k <= kmax; ++k)
    for (int fi = 3; fi >= 0; --fi) cands.push_back({false, k, kFloors[fi]});
  const int nf = *std::max_element(fold.begin(), fold.end()) + 1;
  std::vector<std::vector<double>> lls;
  std::vector<double> means;
  for (const auto& c : cands) {
    std::vector<double> ll(n, -50.0);
    for (int f = 0; f < nf; ++f) {
      std::vector<size_t> tr, te;
      for (size_t i = 0; i < n; ++i) (fold[i] == f ? te : tr).push_back(i);
      if (tr.size() < 2 || te.empty()) continue;
      Mix m = fit_candidate(c, subset(Z, tr), q, rng, borrowed);
      const auto s = m.logpdf(subset(Z, te));
      for (size_t t = 0; t < te.size(); ++t) ll[te[t]] = std::max(s[t], -1e6);
    }
    means.push_back(std::accumulate(ll.begin(), ll.end(), 0.0) / n);
    lls.push_back(std::move(ll));
  }
  const size_t top =
      static_cast<size_t>(std::max_element(means.begin(), means.end()) - means.begin());
  size_t pick = top;
  for (size_t c = 0; c < cands.size(); ++c) {
    double md = 0, sd = 0;
    for (size_t i = 0; i < n; ++i) md += lls[c][i] - lls[top][i];
    md /= n;
    for (size_t i = 0; i < n; ++i) {
      const double d = lls[c][i] - lls[top][i] - md;
      sd += d * d;
    }
    sd = n > 1 ? std::sqrt(sd / (n - 1)) : 0;
    if (md >= -sd / std::sqrt(static_cast<double>(n))) {
      pick = c;
      break;
    }
  }
  if (best_score) *best_score = means[top];
  return fit_candidate(cands[pick], Z, q, rng, borrowed, yaws, ths);
}

RelModel to_rel(const Mix& m, const std::string& type, bool table, int n) {
  RelModel r;
  r.type = type;
  r.table = table;
  r.choice = m.choice;
  r.n = n;
  if (!table) r.seat_weights = m.w;
  for (size_t j = 0; j < m.pi.size(); ++j) {
    r.components.push_back({m.pi[j], m.mu[j], m.cov[j], m.yaw[j].first, m.yaw[j].second});
    r.spread += m.pi[j] * std::sqrt(std::max(m.cov[j].determinant(), 0.0));
  }
  return r;
}

Mix from_rel(const RelModel& r, size_t seats) {
  Mix m;
  m.w = r.table ? std::vector<double>{1.0} : r.seat_weights;
  if (m.w.size() != (r.table ? 1 : seats))
    m.w.assign(r.table ? 1 : seats, 1.0 / std::max<size_t>(seats, 1));
  for (const auto& c : r.components) {
    m.pi.push_back(c.weight);
    m.mu.push_back(c.mean);
    m.cov.push_back(c.cov);
    m.yaw.push_back({c.yaw_mu, c.yaw_kappa});
  }
  return m;
}

// ---- seats -----------------------------------------------------------------------------

struct Pt {
  V2 x;
  std::string type;
  std::optional<double> yaw;
  std::optional<int64_t> ep;
};

// Agglomerative average linkage (UPGMA, Lance-Williams update); clusters holding the same
// episode never merge when eps is given. Returns the partitions from n clusters down.
std::vector<std::vector<int>> average_linkage(const std::vector<V2>& Y,
                                              const std::vector<std::optional<int64_t>>* eps) {
  const size_t n = Y.size();
  std::vector<std::vector<double>> D(n, std::vector<double>(n, 0));
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b) D[a][b] = (Y[a] - Y[b]).norm();
  std::vector<std::vector<size_t>> members(n);
  std::vector<std::set<int64_t>> ep(n);
  std::vector<bool> alive(n, true);
  for (size_t i = 0; i < n; ++i) {
    members[i] = {i};
    if (eps && (*eps)[i]) ep[i].insert(*(*eps)[i]);
  }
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
  std::vector<std::vector<int>> parts{labels()};
  for (size_t left = n; left > 1; --left) {
    double best = kInf;
    size_t ba = 0, bb = 0;
    for (size_t a = 0; a < n; ++a) {
      if (!alive[a]) continue;
      for (size_t b = a + 1; b < n; ++b) {
        if (!alive[b] || D[a][b] >= best) continue;
        bool clash = false;
        for (int64_t e : ep[b])
          if (ep[a].count(e)) {
            clash = true;
            break;
          }
        if (clash) continue;
        best = D[a][b];
        ba = a;
        bb = b;
      }
    }
    if (best == kInf) break;
    const double na = static_cast<double>(members[ba].size()),
                 nb = static_cast<double>(members[bb].size());
    for (size_t c = 0; c < n; ++c) {
      if (!alive[c] || c == ba || c == bb) continue;
      D[ba][c] = D[c][ba] = (na * D[ba][c] + nb * D[bb][c]) / (na + nb);
    }
    members[ba].insert(members[ba].end(), members[bb].begin(), members[bb].end());
    ep[ba].insert(ep[bb].begin(), ep[bb].end());
    alive[bb] = false;
    parts.push_back(labels());
  }
  return parts;
}

struct SeatFit {
  std::vector<Frame> frames;
  std::vector<double> cnt;
  std::map<std::string, V2> offset;  // per type, seat-frame mean
  std::map<std::string, std::optional<double>> ryaw;
};

// Origins o_c and per-type seat-frame means m_t minimising sum |R_c (x - o_c) - m_t|^2;
// gauge: the dish class's weighted mean offset is 0.
SeatFit seats_from_labels(const std::vector<Pt>& P, const std::vector<int>& lab, const Box& box,
                          const ClassTable& classes) {
  SeatFit f;
  const int C = *std::max_element(lab.begin(), lab.end()) + 1;
  f.frames.resize(static_cast<size_t>(C));
  f.cnt.assign(static_cast<size_t>(C), 0);
  std::vector<V2> sum(static_cast<size_t>(C), V2::Zero()), dsum(static_cast<size_t>(C), V2::Zero());
  std::vector<int> dn(static_cast<size_t>(C), 0);
  for (size_t i = 0; i < P.size(); ++i) {
    const size_t c = static_cast<size_t>(lab[i]);
    sum[c] += P[i].x;
    f.cnt[c] += 1;
    if (class_of(classes, P[i].type) == "dish") dsum[c] += P[i].x, ++dn[c];
  }
  std::vector<M2> R(static_cast<size_t>(C));
  for (size_t c = 0; c < static_cast<size_t>(C); ++c) {
    f.frames[c].th = facing_from_box(box, sum[c] / f.cnt[c]);
    f.frames[c].o = dn[c] ? V2(dsum[c] / dn[c]) : V2(sum[c] / f.cnt[c]);
    R[c] = seat_rotation(f.frames[c].th);
  }
  std::set<std::string> types;
  for (const auto& p : P) types.insert(p.type);
  std::vector<std::string> dts;
  for (const auto& t : types)
    if (class_of(classes, t) == "dish") dts.push_back(t);
  if (dts.empty()) dts.assign(types.begin(), types.end());
  std::map<std::string, int> tn;
  for (const auto& p : P) tn[p.type]++;
  for (int it = 0; it < 30; ++it) {
    std::map<std::string, V2> m;
    for (const auto& t : types) m[t] = V2::Zero();
    for (size_t i = 0; i < P.size(); ++i) {
      const size_t c = static_cast<size_t>(lab[i]);
      m[P[i].type] += R[c] * (P[i].x - f.frames[c].o) / tn[P[i].type];
    }
    V2 g = V2::Zero();
    double wt = 0;
    for (const auto& t : dts) g += tn[t] * m[t], wt += tn[t];
    g /= wt;
    for (auto& [t, v] : m) v -= g;
    std::vector<V2> os(static_cast<size_t>(C), V2::Zero());
    for (size_t i = 0; i < P.size(); ++i) {
      const size_t c = static_cast<size_t>(lab[i]);
      os[c] += (P[i].x - R[c].transpose() * m[P[i].type]) / f.cnt[c];
    }
    for (size_t c = 0; c < static_cast<size_t>(C); ++c) f.frames[c].o = os[c];
    f.offset = m;
  }
  for (const auto& t : types) {
    std::vector<std::pair<double, double>> wa;
    for (size_t i = 0; i < P.size(); ++i)
      if (P[i].type == t && P[i].yaw)
        wa.push_back({1.0, *P[i].yaw - f.frames[static_cast<size_t>(lab[i])].th});
    if (wa.empty())
      f.ryaw[t] = std::nullopt;
    else
      f.ryaw[t] = vm_fit(wa).first;
  }
  return f;
}

// Whether the mean place settings of two different seats overlap.
bool settings_collide(const SeatFit& f, const FootprintTable& fp) {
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

std::vector<double> smoothed(const std::vector<double>& cnt) {
  std::vector<double> q(cnt.size());
  double s = 0;
  for (size_t i = 0; i < cnt.size(); ++i) s += q[i] = cnt[i] + 1;
  for (auto& v : q) v /= s;
  return q;
}

// Held-out ll of the dish+cutlery placements under the pooled relative model with these
// seats (each type one relative Gaussian, 1 cm floor).
double seat_cv_score(const std::vector<Pt>& P, const SeatFit& f, bool episodic, uint64_t seed) {
  const auto q = smoothed(f.cnt);
  Sampler rng(seed);
  std::map<std::string, std::vector<size_t>> by;
  for (size_t i = 0; i < P.size(); ++i) by[P[i].type].push_back(i);
  double tot = 0;
  size_t n = 0;
  for (const auto& [t, idx] : by) {
    if (idx.size() < 4) continue;
    std::vector<V2> X;
    std::vector<std::optional<int64_t>> g;
    for (size_t i : idx) X.push_back(P[i].x), g.push_back(P[i].ep);
    const Frames Z = frames_of(X, f.frames);
    const auto fold = cv_folds(idx.size(), episodic ? &g : nullptr, kFolds, rng);
    const int nf = *std::max_element(fold.begin(), fold.end()) + 1;
    for (int k = 0; k < nf; ++k) {
      std::vector<size_t> tr, te;
      for (size_t i = 0; i < idx.size(); ++i) (fold[i] == k ? te : tr).push_back(i);
      if (tr.size() < 2 || te.empty()) continue;
      Mix m = fit_mix(subset(Z, tr), 1, 0.01 * 0.01, q, 1.0, rng, 1);
      for (double v : m.logpdf(subset(Z, te))) tot += std::max(v, -1e6), ++n;
    }
  }
  return n ? tot / static_cast<double>(n) : -kInf;
}

// Within each episode, dishes whose footprints overlap are one setting; each cutlery piece
// joins the nearest dish of its episode. Instance id per point.
std::vector<int> episode_instances(const std::vector<Pt>& P, const ClassTable& classes,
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
        const Pt &pa = P[dishes[a]], &pb = P[dishes[b]];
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

struct SeatResult {
  SeatFit fit;
  std::vector<int> lab;
};

SeatResult find_seats(const std::vector<Pt>& P, const Box& box, const ClassTable& classes,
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
    for (int j = 0; j < ni; ++j) {
      V2 ds = V2::Zero(), as = V2::Zero();
      int dn = 0, an = 0;
      for (size_t i = 0; i < P.size(); ++i) {
        if (inst[i] != j) continue;
        as += P[i].x, ++an;
        if (class_of(classes, P[i].type) == "dish") ds += P[i].x, ++dn;
        eps[static_cast<size_t>(j)] = P[i].ep;
      }
      Y[static_cast<size_t>(j)] = dn ? V2(ds / dn) : V2(as / an);
    }
    for (const auto& plab : average_linkage(Y, &eps)) {
      const int k = *std::max_element(plab.begin(), plab.end()) + 1;
      if (k > kmax) continue;
      std::vector<int> lab(P.size());
      for (size_t i = 0; i < P.size(); ++i) lab[i] = plab[static_cast<size_t>(inst[i])];
      cands.push_back(std::move(lab));
    }
  } else {
    std::vector<V2> X;
    for (const auto& p : P) X.push_back(p.x);
    const int kcap = std::max(1, std::min(kmax, static_cast<int>(P.size()) / 4));
    for (const auto& lab : average_linkage(X, nullptr)) {
      const int k = *std::max_element(lab.begin(), lab.end()) + 1;
      if (k <= kcap) cands.push_back(lab);
    }
  }
  double best = -kInf;
  SeatResult res;
  for (const auto& lab : cands) {
    SeatFit f = seats_from_labels(P, lab, box, classes);
    if (f.frames.size() > 1 && settings_collide(f, fp)) continue;
    const double sc = seat_cv_score(P, f, episodic, opt.seed);
    if (sc > best || res.lab.empty()) {
      best = sc;
      res.fit = std::move(f);
      res.lab = lab;
    }
  }
  if (res.lab.empty()) {  // every candidate collided: one seat
    res.lab.assign(P.size(), 0);
    res.fit = seats_from_labels(P, res.lab, box, classes);
  }
  return res;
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

// ---- frames ------------------------------------------------------------------------------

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

// ---- fitting -----------------------------------------------------------------------------

Arrangement fit_arrangement(const std::vector<ArrangementPoint>& points, const ClassTable& classes,
                            const FootprintTable& fp, std::optional<Box> box_opt,
                            const ArrangementOptions& opt) {
  std::vector<Pt> seat_pts;
  std::map<std::string, std::vector<Pt>> by;
  bool episodic = !points.empty();
  Box ext{kInf, kInf, -kInf, -kInf};
  for (const auto& p : points) {
    Pt q{V2(p.x, p.y), p.type, p.yaw, p.episode};
    episodic = episodic && p.episode.has_value();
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
  const SeatResult sr = find_seats(seat_pts, box, classes, fp, opt);
  Arrangement A;
  const auto q = smoothed(sr.fit.cnt);
  for (size_t s = 0; s < sr.fit.frames.size(); ++s)
    A.seats.push_back({sr.fit.frames[s].o.x(), sr.fit.frames[s].o.y(), sr.fit.frames[s].th, q[s],
                       static_cast<int>(sr.fit.cnt[s])});
  const std::vector<Frame>& seats = sr.fit.frames;
  const std::vector<Frame> table{Frame{}};
  std::vector<double> ths;
  for (const auto& f : seats) ths.push_back(f.th);
  const std::vector<double> table_th{kPi / 2};

  auto prepare = [&](const std::vector<Pt>& ps, bool shared, Frames& Z,
                     std::vector<std::optional<int64_t>>& g,
                     std::vector<std::optional<double>>& y) {
    std::vector<V2> X;
    for (const auto& p : ps) X.push_back(p.x), g.push_back(p.ep), y.push_back(p.yaw);
    Z = frames_of(X, shared ? table : seats);
  };
  auto qof = [&](bool shared) { return shared ? std::vector<double>{1.0} : q; };

  // class models: the shapes that sparse types borrow
  std::map<std::string, Mix> class_models;
  std::set<std::string> cls_names;
  for (const auto& [t, _] : by) cls_names.insert(class_of(classes, t));
  cls_names.erase("other");
  for (const auto& c : cls_names) {
    std::vector<Pt> ps;
    for (const auto& [t, v] : by)
      if (class_of(classes, t) == c) ps.insert(ps.end(), v.begin(), v.end());
    if (ps.size() < 4) continue;
    Frames Z;
    std::vector<std::optional<int64_t>> g;
    std::vector<std::optional<double>> y;
    const bool shared = c == "shared";
    prepare(ps, shared, Z, g, y);
    class_models[c] = select_mix(Z, qof(shared), episodic ? &g : nullptr, opt.seed, kMaxK, nullptr,
                                 nullptr, nullptr);
  }

  auto fit_type = [&](const std::string& t, const std::vector<Pt>& ps, bool shared, double* score) {
    Frames Z;
    std::vector<std::optional<int64_t>> g;
    std::vector<std::optional<double>> y;
    prepare(ps, shared, Z, g, y);
    const std::string c = class_of(classes, t);
    std::optional<Fixed> borrowed;
    if (auto it = class_models.find(c); c != "other" && it != class_models.end())
      borrowed = Fixed{it->second.mu, it->second.cov, it->second.pi};
    const auto* th = shared ? &table_th : &ths;
    if (static_cast<int>(ps.size()) < opt.min_own && borrowed) {
      Sampler rng(opt.seed);
      Mix m = fit_mix(Z, 0, 0, qof(shared), 1.0, rng, 1, &*borrowed, &y, th);
      m.choice = "class " + c;
      if (score) *score = -kInf;
      return m;
    }
    Mix m = select_mix(Z, qof(shared), episodic ? &g : nullptr, opt.seed, kMaxK,
                       borrowed ? &*borrowed : nullptr, &y, th, score);
    if (m.choice == "class") m.choice = "class " + c;
    return m;
  };

  for (const auto& [t, ps] : by) {
    const std::string c = class_of(classes, t);
    bool shared = c == "shared";
    Mix m;
    if (c == "other") {
      if (ps.size() < 4) continue;
      double s0 = -kInf, s1 = -kInf;
      Mix a = fit_type(t, ps, false, &s0), b = fit_type(t, ps, true, &s1);
      shared = s1 > s0;
      m = shared ? b : a;
    } else {
      if (ps.size() < 2) continue;
      m = fit_type(t, ps, shared, nullptr);
    }
    A.models[t] = to_rel(m, t, shared, static_cast<int>(ps.size()));
  }

  // hard seat of every seat-bound training placement
  struct At {
    const Pt* p;
    V2 z;
  };
  std::vector<std::vector<At>> at(seats.size());
  for (const auto& [t, ps] : by) {
    const RelModel* rm = A.model(t);
    if (!rm || rm->table) continue;
    const Mix m = from_rel(*rm, seats.size());
    std::vector<V2> X;
    for (const auto& p : ps) X.push_back(p.x);
    const Frames Z = frames_of(X, seats);
    std::vector<double> L;
    m.comp_logp(Z, L);
    const size_t K = m.pi.size(), S = seats.size();
    for (size_t i = 0; i < ps.size(); ++i) {
      size_t best = 0;
      for (size_t t2 = 1; t2 < S * K; ++t2)
        if (L[i * S * K + t2] > L[i * S * K + best]) best = t2;
      const size_t s = best / K;
      at[s].push_back({&ps[i], Z[s][i]});
    }
  }

  // offsets of o from anchor a at the same seat
  std::vector<std::string> seat_types;
  for (const auto& [t, rm] : A.models)
    if (!rm.table) seat_types.push_back(t);
  for (const auto& o : seat_types) {
    for (const auto& a : seat_types) {
      if (a == o) continue;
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
          if (episodic) {
            for (const At* eo : os)
              for (const At* ea : as)
                if (ea->p->ep == eo->p->ep) {
                  D.push_back(eo->z - ea->z);
                  seat.push_back(s);
                  grp.push_back(eo->p->ep);
                  yaw.push_back(eo->p->yaw ? std::optional<double>(*eo->p->yaw - seats[s].th)
                                           : std::nullopt);
                }
          } else {
            V2 za = V2::Zero();
            for (const At* ea : as) za += ea->z / static_cast<double>(as.size());
            for (const At* eo : os) {
              D.push_back(eo->z - za);
              seat.push_back(s);
              grp.push_back(std::nullopt);
              yaw.push_back(eo->p->yaw ? std::optional<double>(*eo->p->yaw - seats[s].th)
                                       : std::nullopt);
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
      if (D.size() < kMinPairs) continue;
      Mix m;
      const Frames Z{D};
      if (episodic) {
        m = select_mix(Z, {1.0}, &grp, opt.seed, 3, nullptr, nullptr, nullptr);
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
          Eigen::SelfAdjointEigenSolver<M2> es(sample_cov(zo) - sample_cov(za));
          const double w = static_cast<double>(std::min(zo.size(), za.size()));
          acc += w * es.eigenvectors() * es.eigenvalues().cwiseAbs().asDiagonal() *
                 es.eigenvectors().transpose();
          wsum += w;
        }
        const double f = kFloors[0];
        M2 cov = (wsum > 0 ? M2(acc / wsum) : (D.size() > 1 ? sample_cov(D) : M2::Zero())) +
                 f * f * M2::Identity();
        V2 mean = V2::Zero();
        for (const auto& d : D) mean += d / static_cast<double>(D.size());
        m.w = {1.0};
        m.pi = {1.0};
        m.mu = {mean};
        m.cov = {cov};
        m.choice = "pseudo-pairs";
      }
      // hard component of each offset, yaw per component
      std::vector<size_t> lab(D.size(), 0);
      for (size_t i = 0; i < D.size(); ++i) {
        double best = -kInf;
        for (size_t j = 0; j < m.pi.size(); ++j) {
          const double v = std::log(m.pi[j]) + log_gauss(D[i], m.mu[j], m.cov[j]);
          if (v > best) best = v, lab[i] = j;
        }
      }
      m.yaw.clear();
      for (size_t j = 0; j < m.pi.size(); ++j) {
        std::vector<std::pair<double, double>> wa;
        for (size_t i = 0; i < D.size(); ++i)
          if (lab[i] == j && yaw[i]) wa.push_back({1.0, *yaw[i]});
        m.yaw.push_back(vm_fit(wa));
      }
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
        means[seat[i]] += D[i] - m.mu[lab[i]];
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
      for (const auto& c : m.cov) within += c.trace() / 2 / static_cast<double>(m.cov.size());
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
        A.seat_offsets[{o, a, static_cast<int>(s)}] = std::move(rs);
      }
      A.pooled_offsets[{o, a}] = std::move(pooled);
    }
  }
  return A;
}

double arrangement_log_density(const Arrangement& a, const std::string& type,
                               const Eigen::Vector2d& p) {
  const RelModel* rm = a.model(type);
  if (!rm) return -kInf;
  std::vector<Frame> fr;
  if (rm->table) {
    fr.push_back(Frame{});
  } else {
    for (const auto& s : a.seats) fr.push_back({V2(s.x, s.y), s.facing});
  }
  const Mix m = from_rel(*rm, a.seats.size());
  return m.logpdf(frames_of({p}, fr))[0];
}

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
