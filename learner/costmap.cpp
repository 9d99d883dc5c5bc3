#include "learner/costmap.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "base/geometry.h"
#include "db/aliases.h"
#include "db/surfaces.h"

namespace placekb::learner {

// ---- keys ------------------------------------------------------------------------

Key resolve_key(const std::vector<Key>& stored, const KeyFilter& f) {
  auto matches = [&](const Key& k) {
    return (!f.kitchen || *f.kitchen == k.kitchen) && (!f.human || *f.human == k.human) &&
           (!f.context || *f.context == k.context) && (!f.table || *f.table == k.table);
  };
  std::vector<Key> cand;
  for (const auto& k : stored)
    if (matches(k)) cand.push_back(k);
  if (cand.empty()) {
    std::vector<std::string> given;
    if (f.kitchen) given.push_back("kitchen " + *f.kitchen);
    if (f.human) given.push_back("human " + *f.human);
    if (f.context) given.push_back("context " + *f.context);
    if (f.table) given.push_back("table " + *f.table);
    throw Error(Error::Kind::NotFound,
                given.empty() ? std::string("no learned models in the store (run learn first)")
                              : fmt::format("no learned models for {}", fmt::join(given, ", ")));
  }
  struct Part {
    const char* name;
    std::string Key::*field;
  };
  const Part parts[] = {{"kitchen", &Key::kitchen},
                        {"human", &Key::human},
                        {"context", &Key::context},
                        {"table", &Key::table}};
  for (const auto& part : parts) {
    std::set<std::string> values;
    for (const auto& k : cand) values.insert(k.*part.field);
    if (values.size() > 1) {
      throw Error(Error::Kind::Conflict,
                  fmt::format("ambiguous {0}: choose one of {1} (--{0} / {0}(...))", part.name,
                              fmt::join(values, ", ")));
    }
  }
  return cand.front();
}

Key resolve_key(const db::Store& store, const KeyFilter& filter) {
  return resolve_key(stored_keys(store), filter);
}

// ---- small helpers ---------------------------------------------------------------

Weights parse_weights(std::string_view s) {
  if (s == "learned") return Weights::Learned;
  if (s == "uniform") return Weights::Uniform;
  throw Error(Error::Kind::InvalidArgument,
              fmt::format("weights must be learned or uniform, not '{}'", s));
}

const char* weights_name(Weights w) {
  return w == Weights::Learned ? "learned" : "uniform";
}

const char* rule_name(CostmapRule r) {
  switch (r) {
    case CostmapRule::Cut:
      return "cut";
    case CostmapRule::Relation:
      return "relation";
    case CostmapRule::Empty:
      break;
  }
  return "empty";
}

double mixture_density(const std::vector<Component>& components, const Eigen::Vector2d& p) {
  double sum = 0;
  for (const auto& c : components) sum += c.weight * normal(c, p);
  return sum;
}

namespace {

// The component with the highest posterior at p; -1 for a model without components.
int covered_component(const Model& m, double x, double y) {
  int best = -1;
  double best_v = -1;
  const Eigen::Vector2d p(x, y);
  for (const auto& c : m.components) {
    const double v = c.weight * normal(c, p);
    if (v > best_v || (v == best_v && c.index < best)) {
      best_v = v;
      best = c.index;
    }
  }
  return best;
}

}  // namespace

// ---- the engine ------------------------------------------------------------------

struct CostmapEngine::Cache {
  std::optional<std::vector<Key>> keys;
  bool models_loaded = false;
  std::map<std::tuple<Key, std::string, Role>, Model> models;
  std::map<std::tuple<Key, std::string, std::string>, std::vector<Relation>> relations;
  std::map<std::string, std::vector<std::string>> resolved;
  std::map<std::pair<std::string, std::string>, std::optional<Box>> surfaces;
  std::map<std::pair<std::string, std::string>, std::optional<Pose2D>> poses;
};

CostmapEngine::CostmapEngine(const db::Store& store) : store_(store), cache_(new Cache) {}

CostmapEngine::~CostmapEngine() = default;

void CostmapEngine::revalidate() {
  // Another connection's commit or a write of this one drops every cached row.
  const db::ChangeStamp now = store_.change_stamp();
  if (now != seen_) {
    cache_ = std::make_unique<Cache>();
    seen_ = now;
  }
}

const Model* CostmapEngine::model(const Key& key, const std::string& type, Role role) {
  if (!cache_->models_loaded) {
    for (auto& m : load_models(store_)) {
      auto k = std::make_tuple(m.key, m.type, m.role);
      cache_->models.emplace(std::move(k), std::move(m));
    }
    cache_->models_loaded = true;
  }
  auto it = cache_->models.find(std::make_tuple(key, type, role));
  return it == cache_->models.end() ? nullptr : &it->second;
}

const std::vector<Relation>& CostmapEngine::relations(const Key& key, const std::string& a,
                                                      const std::string& b) {
  auto k = std::make_tuple(key, a, b);
  auto it = cache_->relations.find(k);
  if (it == cache_->relations.end())
    it = cache_->relations.emplace(std::move(k), load_relations(store_, key, a, b)).first;
  return it->second;
}

const std::vector<std::string>& CostmapEngine::resolve(const std::string& name) {
  auto it = cache_->resolved.find(name);
  if (it == cache_->resolved.end())
    it = cache_->resolved.emplace(name, db::resolve_type(store_, name)).first;
  return it->second;
}

Key CostmapEngine::resolve_key(const KeyFilter& filter) {
  revalidate();
  if (!cache_->keys) cache_->keys = stored_keys(store_);
  return learner::resolve_key(*cache_->keys, filter);
}

TypeResolution CostmapEngine::resolve_queried(const std::string& name, const Key& key, Role role) {
  const auto& types = resolve(name);
  if (types.empty()) throw Error(Error::Kind::NotFound, fmt::format("unknown type {}", name));
  TypeResolution out;
  out.requested = name;
  const Model* best = nullptr;
  for (const auto& t : types) {  // name order, so a strict > keeps the first on ties
    const Model* m = model(key, t, role);
    if (m) out.candidates.push_back(t);
    if (m && (!best || m->n > best->n)) best = m;
  }
  if (!best) {
    throw Error(Error::Kind::NotFound,
                fmt::format("no {} model for {} under {}/{}/{}/{}", role_name(role),
                            types.size() == 1 && types[0] == name
                                ? name
                                : fmt::format("{} ({})", name, fmt::join(types, "|")),
                            key.kitchen, key.human, key.context, key.table));
  }
  out.type = best->type;
  return out;
}

TypeResolution CostmapEngine::resolve_type(const std::string& name, const Key& key, Role role) {
  revalidate();
  return resolve_queried(name, key, role);
}

std::string CostmapEngine::symbolic_location(const std::string& type, const Key& key, Role role) {
  revalidate();
  const std::string t = resolve_queried(type, key, role).type;
  const Model* m = model(key, t, role);
  if (!m->symbolic_location)
    throw Error(Error::Kind::NotFound,
                fmt::format("the {} model of {} has no symbolic location", role_name(role), t));
  return *m->symbolic_location;
}

Costmap CostmapEngine::query(const CostmapQuery& q) {
  revalidate();
  Costmap out;
  out.key = q.key;
  out.role = q.role;
  out.resolution = resolve_queried(q.type, q.key, q.role);
  out.type = out.resolution.type;
  const Model& om = *model(q.key, out.type, q.role);
  out.surface = om.symbolic_location;
  if (out.surface) {
    auto sk = std::make_pair(q.key.kitchen, *out.surface);
    auto it = cache_->surfaces.find(sk);
    if (it == cache_->surfaces.end())
      it = cache_->surfaces.emplace(sk, db::surface_extent(store_, q.key.kitchen, *out.surface))
               .first;
    out.surface_box = it->second;
  }

  // Models learned in a surface's frame (learn --frame surface) are placed where that
  // surface stands now: placed positions go into its frame to find what they cover, and
  // the returned components come back to the map frame.
  auto frame_pose = [&](const Model& m) -> std::optional<Pose2D> {
    if (m.frame != "surface") return std::nullopt;
    const std::string name = m.surface.value_or(m.symbolic_location.value_or(""));
    auto sk = std::make_pair(m.key.kitchen, name);
    auto it = cache_->poses.find(sk);
    if (it == cache_->poses.end())
      it = cache_->poses.emplace(sk, db::surface_pose(store_, m.key.kitchen, name)).first;
    if (!it->second)
      throw Error(Error::Kind::NotFound,
                  fmt::format("the {} model of {} is in the frame of surface '{}', whose pose is "
                              "unknown (placekb surface set {} {} ...)",
                              role_name(m.role), m.type, name, m.key.kitchen, name));
    return it->second;
  };

  // Resolve every placed name to a VR type with a model, and what it covers.
  std::set<std::string> ignored;
  for (const auto& p : q.placed) {
    const auto& types = resolve(p.type);
    std::string chosen;
    if (std::find(types.begin(), types.end(), out.type) != types.end()) {
      chosen = out.type;
    } else {
      const Model* best = nullptr;
      bool best_rel = false;
      for (const auto& t : types) {
        const Model* m = model(q.key, t, q.role);
        if (!m) continue;
        const bool rel = q.role == Role::Destination && !relations(q.key, t, out.type).empty();
        if (!best || (rel && !best_rel) || (rel == best_rel && m->n > best->n)) {
          best = m;
          best_rel = rel;
        }
      }
      if (best) chosen = best->type;
    }
    if (chosen.empty()) {
      ignored.insert(p.type);
      continue;
    }
    const Model* m = model(q.key, chosen, q.role);
    Pose2D at{p.x, p.y, 0};
    if (auto f = frame_pose(*m)) at = to_surface_frame(at, *f);
    out.placed.push_back({chosen, p.x, p.y, covered_component(*m, at.x, at.y)});
  }
  std::sort(out.placed.begin(), out.placed.end(), [](const auto& a, const auto& b) {
    return std::tie(a.type, a.x, a.y, a.covers) < std::tie(b.type, b.x, b.y, b.covers);
  });
  out.ignored.assign(ignored.begin(), ignored.end());

  std::set<int> covered_o;  // components of o covered by placed o's
  std::set<std::string> anchors;
  for (const auto& p : out.placed) {
    if (p.type == out.type)
      covered_o.insert(p.covers);
    else
      anchors.insert(p.type);
  }

  std::set<int> chosen;
  // Step 2: anchors nearest first. Relations link destination components only, so a
  // storage query is always a cut costmap.
  if (!anchors.empty() && q.role == Role::Destination) {
    std::vector<std::pair<double, std::string>> order;
    for (const auto& a : anchors) {
      const auto& rel = relations(q.key, a, out.type);
      double d = std::numeric_limits<double>::infinity();
      if (!rel.empty()) {
        double sum = 0;
        for (const auto& r : rel) sum += r.distance;
        d = sum / static_cast<double>(rel.size());
      }
      order.emplace_back(d, a);
    }
    std::sort(order.begin(), order.end());
    for (const auto& [d, a] : order) {
      const auto& rel = relations(q.key, a, out.type);
      std::set<int> free;
      for (const auto& p : out.placed) {
        if (p.type != a) continue;
        for (const auto& r : rel) {
          if (r.comp_a == p.covers && !covered_o.count(r.comp_b)) free.insert(r.comp_b);
        }
      }
      if (!free.empty()) {
        chosen = std::move(free);
        out.rule = CostmapRule::Relation;
        out.anchor = a;
        break;
      }
    }
  }
  // Steps 1 and 3: the cut costmap.
  if (out.rule != CostmapRule::Relation) {
    for (const auto& c : om.components)
      if (!covered_o.count(c.index)) chosen.insert(c.index);
    out.rule = CostmapRule::Cut;
  }
  for (const auto& c : om.components)
    if (chosen.count(c.index)) out.components.push_back(c);
  if (out.components.empty()) {
    out.rule = CostmapRule::Empty;
    out.anchor.clear();
    return out;
  }
  if (auto f = frame_pose(om)) {
    const double cs = std::cos(f->yaw), sn = std::sin(f->yaw);
    Eigen::Matrix2d R;
    R << cs, -sn, sn, cs;
    for (auto& c : out.components) {
      auto p = from_surface_frame({c.mean.x(), c.mean.y(), c.yaw_mu}, *f);
      c.mean = {p.x, p.y};
      c.yaw_mu = p.yaw;
      c.cov = R * c.cov * R.transpose();
    }
  }
  double total = 0;
  for (const auto& c : out.components) total += c.weight;
  for (auto& c : out.components) {
    c.weight = (q.weights == Weights::Uniform || !(total > 0))
                   ? 1.0 / static_cast<double>(out.components.size())
                   : c.weight / total;
  }
  return out;
}

Costmap query_costmap(const db::Store& store, const CostmapQuery& q) {
  CostmapEngine engine(store);
  return engine.query(q);
}

}  // namespace placekb::learner
