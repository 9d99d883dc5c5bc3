// The arrangement model in the store: tables placement_classes, seats, arrangement_models
// and arrangement_components (this file is their only reader and writer), the points a
// key's arrangement is fitted on, learning every key, and the placing order.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "base/error.h"
#include "base/interrupt.h"
#include "db/aliases.h"
#include "db/placements.h"
#include "db/surfaces.h"
#include "learner/arrangement.h"

namespace placekb::learner {

namespace {

void bind_key(db::Statement& st, const Key& k) {
  st.bind(1, k.kitchen).bind(2, k.human).bind(3, k.context).bind(4, k.table);
}

std::string join_weights(const std::vector<double>& w) {
  std::string s;
  for (size_t i = 0; i < w.size(); ++i) s += fmt::format("{}{:.17g}", i ? " " : "", w[i]);
  return s;
}

std::vector<double> split_weights(const std::string& s) {
  std::vector<double> w;
  std::istringstream in(s);
  double v;
  while (in >> v) w.push_back(v);
  return w;
}

}  // namespace

// ---- classes ------------------------------------------------------------------------------

ClassTable load_classes(const db::Store& store) {
  ClassTable t;
  auto q = store.cached("SELECT type, class FROM placement_classes ORDER BY type");
  while (q->step()) t[q->text(0)] = q->text(1);
  return t;
}

void set_class(const db::Store& store, const std::string& type, const std::string& cls) {
  if (type.empty() || cls.empty())
    throw Error(Error::Kind::InvalidArgument, "placement class: type and class must not be empty");
  auto st = store.prepare(
      "INSERT INTO placement_classes(type, class, builtin) VALUES (?1, ?2, 0) "
      "ON CONFLICT(type) DO UPDATE SET class = ?2, builtin = 0");
  st.bind(1, type).bind(2, cls).run();
}

// ---- models -------------------------------------------------------------------------------

void save_arrangement(const db::Store& store, const Arrangement& a) {
  db::Transaction tx(store);
  for (const char* sql :
       {"DELETE FROM seats WHERE kitchen = ?1 AND human = ?2 AND context = ?3 AND table_name = ?4",
        "DELETE FROM arrangement_models WHERE kitchen = ?1 AND human = ?2 AND context = ?3 AND "
        "table_name = ?4",
        "DELETE FROM arrangement_components WHERE kitchen = ?1 AND human = ?2 AND context = ?3 "
        "AND table_name = ?4"}) {
    auto st = store.cached(sql);
    bind_key(*st, a.key);
    st->run();
  }
  auto seat = store.cached(
      "INSERT INTO seats(kitchen, human, context, table_name, idx, x, y, facing, weight, n) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  for (size_t i = 0; i < a.seats.size(); ++i) {
    const Seat& s = a.seats[i];
    bind_key(*seat, a.key);
    seat->bind(5, static_cast<int64_t>(i)).bind(6, s.x).bind(7, s.y).bind(8, s.facing);
    seat->bind(9, s.weight).bind(10, s.n);
    seat->run();
    seat->reset();
  }
  auto model = store.cached(
      "INSERT INTO arrangement_models(kitchen, human, context, table_name, type, anchor, seat, "
      "anchor_class, scope, choice, n, spread, seat_weights) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
      "?8, ?9, ?10, ?11, ?12, ?13)");
  auto comp = store.cached(
      "INSERT INTO arrangement_components(kitchen, human, context, table_name, type, anchor, "
      "seat, idx, weight, mean_r, mean_f, cov_rr, cov_rf, cov_ff, yaw_mu, yaw_kappa) VALUES (?1, "
      "?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)");
  auto write = [&](const RelModel& m) {
    bind_key(*model, a.key);
    model->bind(5, m.type).bind(6, m.anchor).bind(7, m.seat).bind(8, m.anchor_class);
    model->bind(9, m.table ? "table" : "seat").bind(10, m.choice).bind(11, m.n);
    model->bind(12, m.spread).bind(13, join_weights(m.seat_weights));
    model->run();
    model->reset();
    for (size_t j = 0; j < m.components.size(); ++j) {
      const RelComponent& c = m.components[j];
      bind_key(*comp, a.key);
      comp->bind(5, m.type).bind(6, m.anchor).bind(7, m.seat).bind(8, static_cast<int64_t>(j));
      comp->bind(9, c.weight).bind(10, c.mean.x()).bind(11, c.mean.y());
      comp->bind(12, c.cov(0, 0)).bind(13, c.cov(0, 1)).bind(14, c.cov(1, 1));
      comp->bind(15, c.yaw_mu).bind(16, c.yaw_kappa);
      comp->run();
      comp->reset();
    }
  };
  for (const auto& [_, m] : a.models) write(m);
  for (const auto& [_, m] : a.pooled_offsets) write(m);
  for (const auto& [_, m] : a.seat_offsets) write(m);
  tx.commit();
}

std::optional<Arrangement> load_arrangement(const db::Store& store, const Key& key) {
  Arrangement a;
  a.key = key;
  {
    auto q = store.cached(
        "SELECT x, y, facing, weight, n FROM seats WHERE kitchen = ?1 AND human = ?2 AND "
        "context = ?3 AND table_name = ?4 ORDER BY idx");
    bind_key(*q, key);
    while (q->step())
      a.seats.push_back(
          {q->real(0), q->real(1), q->real(2), q->real(3), static_cast<int>(q->int64(4))});
  }
  if (a.seats.empty()) return std::nullopt;
  std::map<std::tuple<std::string, std::string, int>, RelModel> all;
  {
    auto q = store.cached(
        "SELECT type, anchor, seat, anchor_class, scope, choice, n, spread, seat_weights FROM "
        "arrangement_models WHERE kitchen = ?1 AND human = ?2 AND context = ?3 AND table_name = "
        "?4");
    bind_key(*q, key);
    while (q->step()) {
      RelModel m;
      m.type = q->text(0);
      m.anchor = q->text(1);
      m.seat = static_cast<int>(q->int64(2));
      m.anchor_class = q->text(3);
      m.table = q->text(4) == "table";
      m.choice = q->text(5);
      m.n = static_cast<int>(q->int64(6));
      m.spread = q->real(7);
      m.seat_weights = split_weights(q->text(8));
      all[{m.type, m.anchor, m.seat}] = std::move(m);
    }
  }
  {
    auto q = store.cached(
        "SELECT type, anchor, seat, weight, mean_r, mean_f, cov_rr, cov_rf, cov_ff, yaw_mu, "
        "yaw_kappa FROM arrangement_components WHERE kitchen = ?1 AND human = ?2 AND context = "
        "?3 AND table_name = ?4 ORDER BY type, anchor, seat, idx");
    bind_key(*q, key);
    while (q->step()) {
      auto it = all.find({q->text(0), q->text(1), static_cast<int>(q->int64(2))});
      if (it == all.end()) continue;
      RelComponent c;
      c.weight = q->real(3);
      c.mean = Eigen::Vector2d(q->real(4), q->real(5));
      c.cov << q->real(6), q->real(7), q->real(7), q->real(8);
      c.yaw_mu = q->real(9);
      c.yaw_kappa = q->real(10);
      it->second.components.push_back(c);
    }
  }
  for (auto& [k, m] : all) {
    const auto& [type, anchor, seat] = k;
    if (anchor.empty())
      a.models[type] = std::move(m);
    else if (seat < 0)
      a.pooled_offsets[{type, anchor}] = std::move(m);
    else
      a.seat_offsets[{type, anchor, seat}] = std::move(m);
  }
  return a;
}

std::vector<Key> arrangement_keys(const db::Store& store) {
  std::vector<Key> out;
  auto q = store.cached(
      "SELECT DISTINCT kitchen, human, context, table_name FROM seats ORDER BY 1, 2, 3, 4");
  while (q->step()) out.push_back({q->text(0), q->text(1), q->text(2), q->text(3)});
  return out;
}

namespace {

// A complete placement as a point of its key, and its destination surface; nullopt for a
// row without a whole destination pose.
std::optional<ArrangementPoint> point_of(const db::PlacementRow& r) {
  if (!r.to.x || !r.to.y || !r.to.yaw) return std::nullopt;
  ArrangementPoint a;
  a.type = r.type;
  a.x = *r.to.x;
  a.y = *r.to.y;
  if (std::isfinite(*r.to.yaw)) a.yaw = *r.to.yaw;
  a.episode = r.episode_id;
  a.time = r.to.time.value_or(0.0);
  return a;
}

// The key's table: the `surfaces` row of its most frequent destination surface.
std::optional<Box> table_box(const db::Store& store, const std::string& kitchen,
                             const std::map<std::string, int>& locations) {
  std::string best;
  int bn = 0;
  for (const auto& [name, n] : locations)
    if (n > bn) best = name, bn = n;
  if (best.empty()) return std::nullopt;
  return db::surface_extent(store, kitchen, best);
}

}  // namespace

std::vector<ArrangementPoint> arrangement_points(const db::Store& store, const Key& key,
                                                 std::optional<Box>* box) {
  db::PlacementFilter f;
  f.kitchen = key.kitchen;
  f.human = key.human;
  f.context = key.context;
  f.table = key.table;
  f.complete_only = true;
  std::vector<ArrangementPoint> out;
  std::map<std::string, int> locations;
  db::for_each_placement(store, f, [&](const db::PlacementRow& r) {
    auto a = point_of(r);
    if (!a) return;
    out.push_back(std::move(*a));
    if (r.to.location) locations[*r.to.location]++;
  });
  if (box) *box = table_box(store, key.kitchen, locations);
  return out;
}

// One read of every complete placement, split by key in the order read: each key's points
// are the rows arrangement_points(key) reads, in its order (the same ORDER BY, filtered).
ArrangementInputs read_arrangement_inputs(const db::Store& store,
                                          const std::set<int64_t>& exclude) {
  ArrangementInputs in;
  in.classes = load_classes(store);
  in.footprints = load_footprints(store);
  std::map<Key, std::pair<std::vector<ArrangementPoint>, std::map<std::string, int>>> by;
  db::PlacementFilter f;
  f.complete_only = true;
  db::for_each_placement(store, f, [&](const db::PlacementRow& r) {
    if (exclude.count(r.pk)) return;
    auto& [pts, locations] = by[Key{r.kitchen, r.human, r.context, r.table}];
    auto a = point_of(r);
    if (!a) return;
    pts.push_back(std::move(*a));
    if (r.to.location) locations[*r.to.location]++;
  });
  for (auto& [key, e] : by)
    in.keys.push_back({key, std::move(e.first), table_box(store, key.kitchen, e.second)});
  for (const Key& k : arrangement_keys(store))
    if (!by.count(k)) in.stale.push_back(k);
  return in;
}

ArrangementFits fit_arrangements(ArrangementInputs in, const ArrangementOptions& opt) {
  ArrangementFits out;
  out.stale = in.stale;
  for (const auto& k : in.keys) {
    check_interrupt();
    bool any = false;
    for (const auto& p : k.points) {
      const std::string c = class_of(in.classes, p.type);
      any = any || c == "dish" || c == "cutlery";
    }
    Arrangement a;
    if (any) {
      a = fit_arrangement(k.points, in.classes, in.footprints, k.box, opt);
      ++out.fitted;
    }
    a.key = k.key;
    out.arrangements.push_back(std::move(a));
  }
  out.inputs = std::move(in);
  return out;
}

ArrangementFits fit_arrangements(const db::Store& store, const ArrangementOptions& opt) {
  return fit_arrangements(read_arrangement_inputs(store), opt);
}

void save_arrangements(const db::Store& store, const ArrangementFits& fits) {
  db::Transaction tx(store);
  for (const Key& stale : fits.stale) {
    Arrangement empty;
    empty.key = stale;
    save_arrangement(store, empty);  // deletes its rows
  }
  for (const Arrangement& a : fits.arrangements) save_arrangement(store, a);
  tx.commit();
}

int learn_arrangements(const db::Store& store, const ArrangementOptions& opt) {
  const ArrangementFits fits = fit_arrangements(store, opt);
  save_arrangements(store, fits);
  return fits.fitted;
}

// ---- placing order -------------------------------------------------------------------------

std::vector<std::string> placement_order(const db::Store& store, const Key& key) {
  db::PlacementFilter f;
  f.kitchen = key.kitchen;
  f.human = key.human;
  f.context = key.context;
  f.table = key.table;
  // per episode, each type's first placement time
  std::map<int64_t, std::map<std::string, double>> first;
  for (const auto& p : db::list_placements(store, f)) {
    if (!p.episode_id) continue;
    const std::optional<double> t = p.to_time ? p.to_time : p.from_time;
    if (!t) continue;
    auto& m = first[*p.episode_id];
    auto it = m.find(p.type);
    if (it == m.end() || *t < it->second) m[p.type] = *t;
  }
  if (first.empty())
    throw Error(Error::Kind::NotFound,
                fmt::format("no episodes for {}/{}/{}/{}: CSV rows have no placing order",
                            key.kitchen, key.human, key.context, key.table));
  // mean normalised rank (0 first .. 1 last) over the episodes that placed the type
  std::map<std::string, std::pair<double, int>> rank;
  for (const auto& [ep, m] : first) {
    std::vector<std::pair<double, std::string>> v;
    for (const auto& [t, time] : m) v.push_back({time, t});
    std::sort(v.begin(), v.end());
    for (size_t i = 0; i < v.size(); ++i) {
      auto& r = rank[v[i].second];
      r.first += v.size() > 1 ? static_cast<double>(i) / static_cast<double>(v.size() - 1) : 0.0;
      r.second++;
    }
  }
  std::vector<std::pair<double, std::string>> order;
  for (const auto& [t, r] : rank) order.push_back({r.first / r.second, t});
  std::sort(order.begin(), order.end());
  std::vector<std::string> out;
  for (const auto& [_, t] : order) out.push_back(t);
  return out;
}

// ---- the engine -----------------------------------------------------------------------------

ArrangementEngine::ArrangementEngine(const db::Store& store) : store_(store) {}

void ArrangementEngine::revalidate() {
  const db::ChangeStamp now = store_.change_stamp();
  if (valid_ && now == seen_) return;
  arr_.clear();
  box_.clear();
  names_.clear();
  fp_.reset();
  seen_ = now;
  valid_ = true;
}

const Arrangement* ArrangementEngine::arrangement(const Key& key) {
  revalidate();
  auto it = arr_.find(key);
  if (it == arr_.end()) it = arr_.emplace(key, load_arrangement(store_, key)).first;
  return it->second ? &*it->second : nullptr;
}

std::string ArrangementEngine::resolve(const Arrangement& a, const std::string& name) {
  revalidate();
  auto it = names_.find(name);
  if (it == names_.end()) it = names_.emplace(name, db::resolve_type(store_, name)).first;
  std::string best;
  int bn = -1;
  for (const auto& t : it->second) {
    const RelModel* m = a.model(t);
    if (m && m->n > bn) best = t, bn = m->n;
  }
  return best;
}

const FootprintTable& ArrangementEngine::footprints() {
  revalidate();
  if (!fp_) fp_ = load_footprints(store_);
  return *fp_;
}

std::optional<Box> ArrangementEngine::surface_box(const Key& key) {
  revalidate();
  auto it = box_.find(key);
  if (it == box_.end()) {
    std::optional<Box> b;
    arrangement_points(store_, key, &b);
    it = box_.emplace(key, b).first;
  }
  return it->second;
}

ArrangementCostmap ArrangementEngine::query(const Key& key, const std::string& type,
                                            std::vector<PlacedPose> placed) {
  const Arrangement* a = arrangement(key);
  if (!a)
    throw Error(Error::Kind::NotFound,
                fmt::format("no arrangement model learned for {}/{}/{}/{} (placekb learn)",
                            key.kitchen, key.human, key.context, key.table));
  const std::string o = resolve(*a, type);
  if (o.empty())
    throw Error(Error::Kind::NotFound, fmt::format("no arrangement model for {}", type));
  for (auto& p : placed) {
    auto it = names_.find(p.type);
    if (it == names_.end()) it = names_.emplace(p.type, db::resolve_type(store_, p.type)).first;
    const auto& ts = it->second;
    if (std::find(ts.begin(), ts.end(), o) != ts.end()) {
      p.type = o;
      continue;
    }
    const std::string r = resolve(*a, p.type);
    if (!r.empty())
      p.type = r;
    else if (!ts.empty())
      p.type = ts.front();
  }
  return arrangement_costmap(*a, o, placed, footprints());
}

}  // namespace placekb::learner
