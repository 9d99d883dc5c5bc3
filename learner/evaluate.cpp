// The evaluation of learner/evaluate.h in one file, past the ~500 lines the rest keeps
// to: its three parts share the fold split, the footprint table, the planner loop and
// the report structs, and reading (a) beside (b) and (c) is how the figures are checked
// against each other; splitting them would spread one method over three files.
#include "learner/evaluate.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "base/error.h"
#include "base/interrupt.h"
#include "db/placements.h"
#include "db/surfaces.h"
#include "learner/arrangement.h"
#include "learner/gaussian.h"

namespace placekb::learner {

namespace {

constexpr double kPi = std::numbers::pi;

// ---- densities -------------------------------------------------------------------

// log of the mixture density (learned weights) at p; components of weight 0 and without
// a density add nothing.
double log_mixture(const std::vector<Component>& comps, const Eigen::Vector2d& p) {
  std::vector<double> terms;
  terms.reserve(comps.size());
  for (const Component& c : comps) {
    if (!(c.weight > 0)) continue;
    if (auto t = log_density_term(c)) terms.push_back((*t)(p.x(), p.y()));
  }
  return log_sum_exp(terms);
}

Box grow(Box b, double x, double y) {
  b.xmin = std::min(b.xmin, x);
  b.xmax = std::max(b.xmax, x);
  b.ymin = std::min(b.ymin, y);
  b.ymax = std::max(b.ymax, y);
  return b;
}

bool inside(const Box& b, double x, double y) {
  return x >= b.xmin && x <= b.xmax && y >= b.ymin && y <= b.ymax;
}

// The most frequent value, ties to the smallest.
std::string mode(const std::map<std::string, int>& counts) {
  std::string best;
  int n = 0;
  for (const auto& [k, c] : counts)
    if (c > n) {
      best = k;
      n = c;
    }
  return best;
}

using Rows = std::vector<db::Placement>;

Rows key_rows(const db::Store& store, const Key& key) {
  db::PlacementFilter f;
  f.complete_only = true;
  f.kitchen = key.kitchen;
  f.human = key.human;
  f.context = key.context;
  f.table = key.table;
  Rows out;
  for (auto& p : db::list_placements(store, f))
    if (p.to && p.to_location) out.push_back(std::move(p));
  return out;
}

Key placements_key(const db::Store& store, const KeyFilter& filter) {
  db::PlacementFilter f;
  f.complete_only = true;
  std::set<Key> keys;
  for (const auto& p : db::list_placements(store, f))
    keys.insert(Key{p.kitchen, p.human, p.context, p.table});
  if (keys.empty()) throw Error(Error::Kind::NotFound, "no complete placements in the store");
  return resolve_key(std::vector<Key>(keys.begin(), keys.end()), filter);
}

// Destination surface of each type: the most frequent to_location.
std::map<std::string, std::string> destination_surfaces(const Rows& rows) {
  std::map<std::string, std::map<std::string, int>> counts;
  for (const auto& p : rows) ++counts[p.type][*p.to_location];
  std::map<std::string, std::string> out;
  for (const auto& [t, c] : counts) out[t] = mode(c);
  return out;
}

struct SurfaceBoxes {
  std::map<std::string, Box> box;
  std::map<std::string, std::string> source;
};

// Per destination surface: the surfaces row grown to hold every placement on it, or the
// placements' bounding box.
SurfaceBoxes surface_boxes(const db::Store& store, const Key& key, const Rows& rows,
                           const std::map<std::string, std::string>& dest) {
  SurfaceBoxes out;
  std::map<std::string, std::optional<Box>> pts;
  for (const auto& p : rows) {
    if (dest.at(p.type) != *p.to_location) continue;
    auto& b = pts[*p.to_location];
    b = b ? grow(*b, p.to->x, p.to->y) : Box{p.to->x, p.to->y, p.to->x, p.to->y};
  }
  for (const auto& [surface, b] : pts) {
    if (auto s = db::surface_extent(store, key.kitchen, surface)) {
      out.box[surface] = grow(grow(*s, b->xmin, b->ymin), b->xmax, b->ymax);
      out.source[surface] = "surfaces";
    } else {
      out.box[surface] = *b;
      out.source[surface] = "placements";
    }
  }
  return out;
}

double area(const Box& b) {
  return (b.xmax - b.xmin) * (b.ymax - b.ymin);
}

// ---- (a) held-out fit ------------------------------------------------------------

// The median (mean of the two middle values for an even count); 0 for none.
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

// The percentage of i with model[i] > baseline[i].
double wins(const std::vector<double>& model, const std::vector<double>& baseline) {
  if (model.empty()) return 0;
  size_t w = 0;
  for (size_t i = 0; i < model.size(); ++i) w += model[i] > baseline[i];
  return 100.0 * static_cast<double>(w) / static_cast<double>(model.size());
}

FitReport held_out_fit(const db::Store& store, const Key& key, const EvalOptions& o) {
  const Rows rows = key_rows(store, key);
  FitReport r;
  if (rows.empty()) return r;
  const auto dest = destination_surfaces(rows);
  const SurfaceBoxes boxes = surface_boxes(store, key, rows, dest);
  r.boxes = boxes.box;
  r.box_source = boxes.source;

  // Fold of each row.
  std::vector<int> fold(rows.size());
  const bool episodic =
      std::all_of(rows.begin(), rows.end(), [](const auto& p) { return !p.episode.empty(); });
  if (episodic) {
    std::map<std::string, int> ids;
    for (const auto& p : rows) ids.emplace(p.episode, 0);
    int i = 0;
    for (auto& [name, id] : ids) id = i++;
    for (size_t j = 0; j < rows.size(); ++j) fold[j] = ids[rows[j].episode];
    r.method = "leave-one-episode-out";
    r.folds = i;
  } else {
    const int k = std::min<int>(o.folds, static_cast<int>(rows.size()));
    std::vector<size_t> perm(rows.size());
    for (size_t j = 0; j < perm.size(); ++j) perm[j] = j;
    Sampler s(o.seed);
    for (size_t j = perm.size(); j > 1; --j) {
      const size_t m = std::min(j - 1, static_cast<size_t>(s.uniform() * static_cast<double>(j)));
      std::swap(perm[j - 1], perm[m]);
    }
    for (size_t j = 0; j < perm.size(); ++j) fold[perm[j]] = static_cast<int>(j % k);
    r.method = "k-fold";
    r.folds = k;
  }

  std::map<std::string, std::vector<size_t>> by_type;
  for (size_t j = 0; j < rows.size(); ++j) by_type[rows[j].type].push_back(j);

  // The arrangement model of each fold, fitted on every type's training rows.
  std::vector<std::optional<Arrangement>> arr(static_cast<size_t>(r.folds));
  if (o.arrangement) {
    const ClassTable classes = load_classes(store);
    std::map<std::string, int> loc;
    for (const auto& p : rows) ++loc[*p.to_location];
    const std::optional<Box> table = db::surface_extent(store, key.kitchen, mode(loc));
    for (int f = 0; f < r.folds; ++f) {
      std::vector<ArrangementPoint> pts;
      for (size_t j = 0; j < rows.size(); ++j) {
        if (fold[j] == f) continue;
        ArrangementPoint a;
        a.type = rows[j].type;
        a.x = rows[j].to->x;
        a.y = rows[j].to->y;
        if (std::isfinite(rows[j].to->yaw)) a.yaw = rows[j].to->yaw;
        a.episode = rows[j].episode_id;
        pts.push_back(std::move(a));
      }
      try {
        ArrangementOptions ao;
        ao.seed = o.seed;
        arr[static_cast<size_t>(f)] = fit_arrangement(pts, classes, o.footprints, table, ao);
      } catch (const Error& e) {
        if (e.kind() != Error::Kind::InvalidInput) throw;  // no dishes or cutlery: none
      }
    }
  }

  double all_u = 0, all_s = 0, all_b = 0, all_a = 0;
  int all_n = 0;
  std::vector<double> all_ls, all_lb, all_uu, all_la;
  double all_ks = 0, all_kb = 0;
  int all_fits = 0;
  for (const auto& [type, idx] : by_type) {
    FitScore sc;
    double su = 0, ss = 0, sb = 0, ks = 0, kb = 0;
    std::vector<double> ls, lb, la;
    double sa = 0;
    int fits = 0;
    const std::string& surface = dest.at(type);
    const double uniform = -std::log(area(boxes.box.at(surface)));
    for (int f = 0; f < r.folds; ++f) {
      check_interrupt();
      std::vector<size_t> test, train;
      for (size_t j : idx) {
        if (fold[j] != f)
          train.push_back(j);
        else if (*rows[j].to_location == surface)
          test.push_back(j);
      }
      if (test.empty()) continue;
      if (static_cast<int>(train.size()) < o.min_samples) {
        r.unscored += static_cast<int>(test.size());
        continue;
      }
      Points X(static_cast<Eigen::Index>(train.size()), 2);
      std::vector<double> yaws(train.size());
      for (size_t t = 0; t < train.size(); ++t) {
        X(static_cast<Eigen::Index>(t), 0) = rows[train[t]].to->x;
        X(static_cast<Eigen::Index>(t), 1) = rows[train[t]].to->y;
        yaws[t] = rows[train[t]].to->yaw;
      }
      LearnOptions lo;
      lo.max_components = o.max_components;
      lo.min_samples = o.min_samples;
      lo.seed = o.seed;
      lo.criterion = Criterion::Silhouette;
      const Model ms = fit_model(X, yaws, lo, 0);
      lo.criterion = Criterion::Bic;
      const Model mb = fit_model(X, yaws, lo, 0);
      ks += static_cast<double>(ms.components.size());
      kb += static_cast<double>(mb.components.size());
      ++fits;
      for (size_t j : test) {
        const Eigen::Vector2d p(rows[j].to->x, rows[j].to->y);
        su += uniform;
        ls.push_back(log_mixture(ms.components, p));
        lb.push_back(log_mixture(mb.components, p));
        ss += ls.back();
        sb += lb.back();
        if (const auto& a = arr[static_cast<size_t>(f)]) {
          const double v = arrangement_log_density(*a, type, p);
          la.push_back(std::isfinite(v) ? v : uniform);  // no model: nothing learned
        } else {
          la.push_back(uniform);
        }
        sa += la.back();
        all_uu.push_back(uniform);
        ++sc.scored;
      }
    }
    if (sc.scored == 0) continue;
    sc.uniform = su / sc.scored;
    sc.silhouette = ss / sc.scored;
    sc.bic = sb / sc.scored;
    sc.silhouette_k = ks / fits;
    sc.bic_k = kb / fits;
    sc.silhouette_median = median(ls);
    sc.bic_median = median(lb);
    sc.arrangement = sa / sc.scored;
    sc.arrangement_median = median(la);
    sc.arrangement_wins = wins(la, std::vector<double>(la.size(), uniform));
    all_la.insert(all_la.end(), la.begin(), la.end());
    all_a += sa;
    sc.silhouette_wins = wins(ls, std::vector<double>(ls.size(), uniform));
    sc.bic_wins = wins(lb, std::vector<double>(lb.size(), uniform));
    all_ls.insert(all_ls.end(), ls.begin(), ls.end());
    all_lb.insert(all_lb.end(), lb.begin(), lb.end());
    r.types[type] = sc;
    all_u += su;
    all_s += ss;
    all_b += sb;
    all_n += sc.scored;
    all_ks += ks;
    all_kb += kb;
    all_fits += fits;
  }
  if (all_n > 0) {
    r.overall.scored = all_n;
    r.overall.uniform = all_u / all_n;
    r.overall.silhouette = all_s / all_n;
    r.overall.bic = all_b / all_n;
    r.overall.silhouette_k = all_ks / all_fits;
    r.overall.bic_k = all_kb / all_fits;
    r.overall.silhouette_median = median(all_ls);
    r.overall.bic_median = median(all_lb);
    r.overall.arrangement = all_a / all_n;
    r.overall.arrangement_median = median(all_la);
    r.overall.arrangement_wins = wins(all_la, all_uu);
    r.overall.silhouette_wins = wins(all_ls, all_uu);
    r.overall.bic_wins = wins(all_lb, all_uu);
  }
  return r;
}

// ---- (b) simulation --------------------------------------------------------------

// Facing of a seat at (x, y): into the table across the nearest edge of the box.
double facing_from_edge(const Box& t, double x, double y) {
  const double d[4] = {std::abs(x - t.xmax), std::abs(x - t.xmin), std::abs(y - t.ymin),
                       std::abs(y - t.ymax)};
  const double facing[4] = {kPi, 0, kPi / 2, -kPi / 2};
  return facing[std::min_element(d, d + 4) - d];
}

size_t nearest_seat(const std::vector<SeatTruth>& seats, const Pose& p) {
  size_t best = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < seats.size(); ++i) {
    const double d = std::hypot(seats[i].x - p.x, seats[i].y - p.y);
    if (d < bd) {
      bd = d;
      best = i;
    }
  }
  return best;
}

SimReport simulate(const db::Store& store, PlacementEngine& engine, const Key& key,
                   const EvalOptions& o) {
  SimReport r;
  r.runs = o.runs;
  r.seats = o.seats;
  r.objects = o.objects;

  // The table: the bowl's destination surface box, else the placements' box.
  const Costmap bowls =
      engine.thesis().query({o.bowl, key, Role::Destination, {}, Weights::Learned});
  const Rows rows = key_rows(store, key);
  const auto dest = destination_surfaces(rows);
  const SurfaceBoxes boxes = surface_boxes(store, key, rows, dest);
  if (bowls.surface_box) {
    r.table = *bowls.surface_box;
  } else if (bowls.surface && boxes.box.count(*bowls.surface)) {
    r.table = boxes.box.at(*bowls.surface);
  } else {
    throw Error(Error::Kind::NotFound,
                fmt::format("no table extent known for {}'s destination", bowls.type));
  }

  if (o.seats_truth) {
    r.seat_list = *o.seats_truth;
    r.seats_source = "ground truth";
  } else {
    for (const Component& c : bowls.components)
      r.seat_list.push_back({fmt::format("{} {}", bowls.type, c.index), c.mean.x(), c.mean.y(),
                             facing_from_edge(r.table, c.mean.x(), c.mean.y())});
    r.seats_source = "bowl components";
  }
  if (r.seat_list.empty()) throw Error(Error::Kind::NotFound, "no seats known");

  Sampler sampler;
  for (int run = 0; run < o.runs; ++run) {
    check_interrupt();  // SIGINT/SIGTERM in the CLI (base/interrupt.h)
    sampler.seed(o.seed + static_cast<uint64_t>(run));
    const auto plan =
        plan_table(engine, key, o.seats, o.objects, sampler, ModelChoice::Thesis, 1.0);
    std::vector<const PlannedObject*> placed;
    for (const auto& p : plan) {
      ++r.requested;
      if (!p.placed) continue;
      ++r.placed;
      placed.push_back(&p);
      if (inside(r.table, p.pose.x, p.pose.y)) ++r.on_table;
    }
    for (const auto* s : placed) {
      if (s->name != o.spoon) continue;
      ++r.spoons;
      const size_t seat = nearest_seat(r.seat_list, s->pose);
      const double phi = r.seat_list[seat].facing;
      const Eigen::Vector2d right(std::sin(phi), -std::cos(phi)), fwd(std::cos(phi), std::sin(phi));
      for (const auto* b : placed) {
        if (b->name != o.bowl || nearest_seat(r.seat_list, b->pose) != seat) continue;
        const Eigen::Vector2d d(s->pose.x - b->pose.x, s->pose.y - b->pose.y);
        if (d.norm() <= o.spoon_tolerance && d.dot(right) > std::abs(d.dot(fwd))) {
          ++r.spoons_right;
          break;
        }
      }
    }
    int pairs = 0;
    for (size_t i = 0; i < placed.size(); ++i)
      for (size_t j = i + 1; j < placed.size(); ++j) {
        const auto* a = placed[i];
        const auto* b = placed[j];
        if (footprints_overlap(footprint_of(o.footprints, a->type), a->pose,
                               footprint_of(o.footprints, b->type), b->pose)) {
          ++pairs;
          const auto& [x, y] = std::minmax(a->type, b->type);
          ++r.overlaps_by_pair[x + "/" + y];
        }
      }
    r.overlap_pairs += pairs;
    if (pairs) ++r.runs_with_overlap;
  }
  return r;
}

}  // namespace

// ---- public ----------------------------------------------------------------------

std::vector<PlannedObject> plan_table(PlacementEngine& engine, const Key& key, int seats,
                                      const std::vector<std::string>& objects, Sampler& sampler,
                                      ModelChoice model, double spread) {
  std::vector<PlannedObject> out;
  std::vector<PlacedInput> placed;
  for (int round = 0; round < seats; ++round) {
    for (const std::string& name : objects) {
      PlannedObject po;
      po.round = round;
      po.name = name;
      try {
        const PlacementAnswer a =
            engine.query({name, key, Role::Destination, placed, model, Weights::Learned});
        po.type = a.type;
        po.rule = a.rule;
        po.arrangement = a.model == AnsweringModel::Arrangement;
        if (auto p = sample_pose(a, sampler, spread)) {
          po.pose = *p;
          po.placed = true;
          placed.push_back({name, p->x, p->y, p->yaw});
        }
      } catch (const Error& e) {
        if (e.kind() != Error::Kind::NotFound) throw;
      }
      out.push_back(std::move(po));
    }
  }
  return out;
}

namespace {

// A target offset (seat frame) with its relative yaw (nullopt: not judged).
struct Target {
  Eigen::Vector2d offset;
  std::optional<double> yaw;
};

// Modes of demonstrated offsets: greedy clusters of radius r around the densest points;
// clusters holding fewer than 10 % of the offsets are dropped.
std::vector<Target> offset_modes(const std::vector<Eigen::Vector2d>& d,
                                 const std::vector<std::optional<double>>& yaw, double r) {
  std::vector<Target> out;
  std::vector<bool> used(d.size(), false);
  for (;;) {
    size_t best = d.size();
    int bn = 0;
    for (size_t i = 0; i < d.size(); ++i) {
      if (used[i]) continue;
      int n = 0;
      for (size_t j = 0; j < d.size(); ++j) n += !used[j] && (d[j] - d[i]).norm() <= r;
      if (n > bn) bn = n, best = i;
    }
    if (best == d.size() || bn < std::max<double>(2.0, 0.1 * static_cast<double>(d.size()))) break;
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    double c = 0, sn = 0;
    int ny = 0;
    for (size_t j = 0; j < d.size(); ++j) {
      if (used[j] || (d[j] - d[best]).norm() > r) continue;
      used[j] = true;
      m += d[j] / bn;
      if (yaw[j]) c += std::cos(*yaw[j]), sn += std::sin(*yaw[j]), ++ny;
    }
    out.push_back({m, ny ? std::optional<double>(std::atan2(sn, c)) : std::nullopt});
  }
  return out;
}

// The position nearest to goal at which footprint f (at yaw) overlaps no keep-out object:
// goal itself when it is clear, else the smallest clearing distance over 72 directions
// (5 mm steps, then bisected to 0.1 mm). A radial push away from the bowl's centre is not
// the nearest clear pose for an elongated footprint beside a round one: a spoon target
// 4 cm right of a bowl would be pushed diagonally far behind it.
Eigen::Vector2d nearest_clear(const Footprint& f, const Eigen::Vector2d& goal, double yaw,
                              const std::vector<Keepout>& ko) {
  auto clear = [&](const Eigen::Vector2d& p) {
    return !overlaps_keepout(f, {p.x(), p.y(), yaw}, ko);
  };
  if (clear(goal)) return goal;
  constexpr int kDirs = 72;
  constexpr double kStep = 0.005, kMax = 0.5;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d out = goal;
  for (int k = 0; k < kDirs; ++k) {
    const double th = 2 * kPi * k / kDirs;
    const Eigen::Vector2d dir(std::cos(th), std::sin(th));
    double hi = kStep;
    while (hi <= kMax && hi < best && !clear(goal + hi * dir)) hi += kStep;
    if (hi > kMax || hi >= best) continue;
    double lo = hi - kStep;
    while (hi - lo > 1e-4) {
      const double mid = (lo + hi) / 2;
      (clear(goal + mid * dir) ? hi : lo) = mid;
    }
    if (hi < best) best = hi, out = goal + hi * dir;
  }
  return out;
}

ArrangementReport simulate_arrangement(const db::Store& store, PlacementEngine& engine,
                                       const Key& key, const EvalOptions& o, const Box& table) {
  ArrangementReport rep;
  ArrangementEngine& arr = engine.arrangement();
  const Arrangement* a = arr.arrangement(key);
  if (!a) return rep;
  rep.learned_seats = static_cast<int>(a->seats.size());
  rep.spread = o.spread;
  const FootprintTable& fp = o.footprints;
  const Rows rows = key_rows(store, key);
  const bool episodic = !rows.empty() && std::all_of(rows.begin(), rows.end(), [](const auto& p) {
    return !p.episode.empty();
  });
  // The VR types of the objects, as the planner's queries resolve them.
  std::vector<std::string> types;
  for (const auto& n : o.objects) types.push_back(arr.resolve(*a, n));
  const std::string first = types.empty() ? "" : types[0];
  auto frame_at = [&](const Eigen::Vector2d& b) {
    return Seat{b.x(), b.y(), facing_from_box(table, b), 1, 0};
  };
  // Targets per object (index into objects), from the data.
  std::map<size_t, std::vector<Target>> targets;
  std::optional<Model> bowl_model;
  std::vector<Relation> spoon_rel;
  std::optional<Model> spoon_model;
  if (episodic) {
    rep.target = "demonstrated offsets (episodes)";
    for (size_t k = 1; k < types.size(); ++k) {
      std::vector<Eigen::Vector2d> d;
      std::vector<std::optional<double>> y;
      const bool box = footprint_of(fp, types[k]).shape == Footprint::Shape::Box;
      for (const auto& p : rows) {
        if (p.type != types[k]) continue;
        const db::Placement* nb = nullptr;
        double bd = 0.5;
        for (const auto& q : rows) {
          if (q.type != first || q.episode != p.episode) continue;
          const double dd = std::hypot(q.to->x - p.to->x, q.to->y - p.to->y);
          if (dd < bd) bd = dd, nb = &q;
        }
        if (!nb) continue;
        const Seat s = frame_at({nb->to->x, nb->to->y});
        d.push_back(to_seat_frame(s, {p.to->x, p.to->y}));
        y.push_back(box && std::isfinite(p.to->yaw)
                        ? std::optional<double>(wrap_angle(p.to->yaw - s.facing))
                        : std::nullopt);
      }
      targets[k] = offset_modes(d, y, o.spoon_tolerance / 3);
    }
  } else {
    rep.target = "thesis relation (CSV)";
    bowl_model = load_model(store, key, first, Role::Destination);
    const auto sp = std::find(o.objects.begin(), o.objects.end(), o.spoon);
    if (sp != o.objects.end() && bowl_model) {
      const std::string st = types[static_cast<size_t>(sp - o.objects.begin())];
      spoon_model = load_model(store, key, st, Role::Destination);
      spoon_rel = load_relations(store, key, first, st);
    }
  }
  Sampler sampler;
  for (int seats = 1; seats <= o.max_seat_rounds; ++seats) {
    ArrangementSim sim;
    sim.seats = seats;
    sim.runs = o.runs;
    for (int run = 0; run < o.runs; ++run) {
      sampler.seed(o.seed + static_cast<uint64_t>(run));
      const auto plan =
          plan_table(engine, key, seats, o.objects, sampler, ModelChoice::Default, o.spread);
      std::vector<const PlannedObject*> placed;
      for (const auto& p : plan) {
        ++sim.requested;
        if (p.placed) ++sim.placed, placed.push_back(&p);
      }
      int pairs = 0;
      for (size_t i = 0; i < placed.size(); ++i)
        for (size_t j = i + 1; j < placed.size(); ++j)
          pairs += footprints_overlap(footprint_of(fp, placed[i]->type), placed[i]->pose,
                                      footprint_of(fp, placed[j]->type), placed[j]->pose);
      sim.overlap_pairs += pairs;
      sim.runs_with_overlap += pairs > 0;
      // relative correctness, per round against its first object
      const size_t per = o.objects.size();
      for (size_t i = 0; i + per <= plan.size(); i += per) {
        const PlannedObject& b = plan[i];
        if (!b.placed) continue;
        const Eigen::Vector2d bp(b.pose.x, b.pose.y);
        const Seat s = frame_at(bp);
        const Footprint bfp = footprint_of(fp, b.type);
        std::vector<Keepout> ko{{b.type, b.pose.x, b.pose.y, b.pose.yaw, bfp}};
        for (size_t k = 1; k < per; ++k) {
          const PlannedObject& x = plan[i + k];
          std::vector<Target> ts;
          if (episodic) {
            ts = targets[k];
          } else if (o.objects[k] == o.spoon && bowl_model && spoon_model) {
            // the covering bowl component, its related spoon component
            int cover = -1;
            double bv = -std::numeric_limits<double>::infinity();
            for (const auto& c : bowl_model->components) {
              const double v = std::log(c.weight) + std::log(std::max(normal(c, bp), 1e-300));
              if (v > bv) bv = v, cover = c.index;
            }
            for (const auto& rel : spoon_rel)
              if (rel.comp_a == cover)
                for (const auto& bc : bowl_model->components)
                  for (const auto& sc : spoon_model->components)
                    if (bc.index == cover && sc.index == rel.comp_b)
                      // the spoon component's own yaw where it has one (kappa > 0)
                      ts.push_back({to_seat_frame(s, bp + (sc.mean - bc.mean)),
                                    sc.yaw_kappa > 0
                                        ? std::optional<double>(wrap_angle(sc.yaw_mu - s.facing))
                                        : std::nullopt});
          }
          if (ts.empty()) continue;
          ++sim.judged;
          auto& bo = sim.by_object[o.objects[k]];
          ++bo.second;
          if (!x.placed) continue;
          const Footprint xf = footprint_of(fp, x.type);
          bool ok = false;
          for (const auto& t : ts) {
            Eigen::Vector2d goal = from_seat_frame(s, t.offset);
            const double gyaw = t.yaw ? s.facing + *t.yaw : x.pose.yaw;
            const Footprint gf =
                t.yaw || xf.shape == Footprint::Shape::Circle ? xf : without_yaw(xf);
            // the nearest pose to the target that clears the bowl
            goal = nearest_clear(gf, goal, gyaw, ko);
            const bool near = std::hypot(x.pose.x - goal.x(), x.pose.y - goal.y()) <= 0.05;
            const bool turned = !t.yaw || xf.shape != Footprint::Shape::Box ||
                                std::abs(wrap_angle(x.pose.yaw - gyaw)) <= 20 * kPi / 180;
            ok = ok || (near && turned);
          }
          if (ok) ++sim.correct, ++bo.first;
        }
      }
    }
    rep.sims.push_back(std::move(sim));
  }
  return rep;
}

}  // namespace

EvalReport evaluate(const db::Store& store, const EvalOptions& o) {
  if (o.runs < 0) throw Error(Error::Kind::InvalidArgument, "runs must be >= 0");
  if (o.seats < 1) throw Error(Error::Kind::InvalidArgument, "seats must be >= 1");
  if (o.folds < 2) throw Error(Error::Kind::InvalidArgument, "folds must be >= 2");
  if (o.min_samples < 1) throw Error(Error::Kind::InvalidArgument, "min-samples must be >= 1");
  if (o.max_components < 1)
    throw Error(Error::Kind::InvalidArgument, "max-components must be >= 1");
  if (!(o.spoon_tolerance > 0))
    throw Error(Error::Kind::InvalidArgument, "the spoon tolerance must be positive");
  EvalReport r;
  if (o.simulate) {
    PlacementEngine engine(store);
    r.key = engine.resolve_key(o.key);
    r.sim = simulate(store, engine, r.key, o);
    if (o.arrangement) r.arrangement = simulate_arrangement(store, engine, r.key, o, r.sim->table);
  } else {
    r.key = placements_key(store, o.key);
  }
  if (o.fit) r.fit = held_out_fit(store, r.key, o);
  return r;
}

}  // namespace placekb::learner
