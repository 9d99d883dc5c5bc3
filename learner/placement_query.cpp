#include "learner/placement_query.h"

#include <fmt/format.h>

#include <algorithm>

namespace placekb::learner {

ModelChoice parse_model_choice(std::string_view s) {
  if (s == "default" || s == "auto") return ModelChoice::Default;
  if (s == "thesis") return ModelChoice::Thesis;
  if (s == "arrangement") return ModelChoice::Arrangement;
  throw Error(Error::Kind::InvalidArgument,
              fmt::format("model must be thesis or arrangement, not '{}'", s));
}

const char* model_name(AnsweringModel m) {
  return m == AnsweringModel::Arrangement ? "arrangement" : "thesis";
}

PlacementAnswer thesis_answer(const Costmap& cm) {
  PlacementAnswer a;
  a.model = AnsweringModel::Thesis;
  a.type = cm.type;
  a.resolution = cm.resolution;
  a.key = cm.key;
  a.role = cm.role;
  a.rule = rule_name(cm.rule);
  a.anchor = cm.anchor;
  a.components = cm.components;
  for (const auto& p : cm.placed) {
    PlacementAnswer::Placed q;
    q.type = p.type;
    q.x = p.x;
    q.y = p.y;
    q.covers = p.covers;
    a.placed.push_back(std::move(q));
  }
  a.surface = cm.surface;
  a.surface_box = cm.surface_box;
  return a;
}

Grid make_grid(const PlacementAnswer& a, double resolution) {
  // grid_box and make_grid read only the components and the surface box.
  Costmap cm;
  cm.components = a.components;
  cm.surface_box = a.surface_box;
  if (!a.has_keepout) return make_grid(cm, resolution);
  Grid g = make_grid(cm, resolution, kArrangementNegligible);
  mask_grid(g, a.components, a.footprint, a.keepout);
  return g;
}

std::optional<Pose> sample_pose(const PlacementAnswer& a, Sampler& sampler, double spread) {
  if (a.components.empty()) return std::nullopt;
  if (a.has_keepout) return sample_avoiding(a.components, a.footprint, a.keepout, sampler, spread);
  return sampler.sample(a.components, spread);
}

PlacementEngine::PlacementEngine(const db::Store& store)
    : store_(store), thesis_(store), arrangement_(store) {}

AnsweringModel PlacementEngine::choose_model(const PlacementRequest& r) {
  if (r.role != Role::Destination || r.model == ModelChoice::Thesis) return AnsweringModel::Thesis;
  if (r.model == ModelChoice::Arrangement) return AnsweringModel::Arrangement;
  const Arrangement* a = arrangement_.arrangement(r.key);
  return a && !arrangement_.resolve(*a, r.type).empty() ? AnsweringModel::Arrangement
                                                        : AnsweringModel::Thesis;
}

PlacementAnswer PlacementEngine::query(const PlacementRequest& r) {
  return choose_model(r) == AnsweringModel::Arrangement ? query_arrangement(r) : query_thesis(r);
}

PlacementAnswer PlacementEngine::query_thesis(const PlacementRequest& r) {
  CostmapQuery q{r.type, r.key, r.role, {}, r.weights};
  for (const auto& p : r.placed) q.placed.push_back({p.type, p.x, p.y});
  const Costmap cm = thesis_.query(q);
  PlacementAnswer a = thesis_answer(cm);
  // The costmap keeps names and positions; the caller's yaw and the store's footprint
  // are for the pictures. Matched by position, each request entry once.
  std::vector<bool> used(r.placed.size(), false);
  const FootprintTable& fp = arrangement_.footprints();
  for (auto& p : a.placed) {
    p.footprint = footprint_of(fp, p.type);
    for (size_t i = 0; i < r.placed.size(); ++i)
      if (!used[i] && r.placed[i].x == p.x && r.placed[i].y == p.y) {
        used[i] = true;
        p.yaw = r.placed[i].yaw;
        break;
      }
  }
  // The thesis model ignores a name (it has no model): every object of that name.
  for (const auto& p : r.placed)
    if (std::binary_search(cm.ignored.begin(), cm.ignored.end(), p.type)) a.ignored.push_back(p);
  return a;
}

PlacementAnswer PlacementEngine::query_arrangement(const PlacementRequest& r) {
  std::vector<PlacedPose> placed;
  placed.reserve(r.placed.size());
  for (const auto& p : r.placed) placed.push_back({p.type, p.x, p.y, p.yaw});
  ArrangementCostmap am = arrangement_.query(r.key, r.type, placed);
  PlacementAnswer a;
  a.model = AnsweringModel::Arrangement;
  a.type = am.type;
  // The arrangement resolves a name to the one type it has the most placements of.
  a.resolution = {r.type, am.type, {am.type}};
  a.key = r.key;
  a.role = Role::Destination;
  a.rule = am.rule;
  a.components = std::move(am.components);
  a.seat_of = std::move(am.seat_of);
  a.anchor_of = std::move(am.anchor_of);
  // One anchor type for every component (the usual started setting) is the answer's.
  if (!a.anchor_of.empty() &&
      std::all_of(a.anchor_of.begin(), a.anchor_of.end(),
                  [&](const std::string& t) { return t == a.anchor_of.front(); }))
    a.anchor = a.anchor_of.front();
  if (r.weights == Weights::Uniform)
    for (auto& c : a.components) c.weight = 1.0 / static_cast<double>(a.components.size());
  const FootprintTable& fp = arrangement_.footprints();
  for (const auto& e : am.explained) {
    PlacementAnswer::Placed p;
    p.type = e.placed.type;
    p.x = e.placed.x;
    p.y = e.placed.y;
    p.yaw = e.placed.yaw;
    p.covers = e.seat;
    p.footprint = footprint_of(fp, p.type);
    a.placed.push_back(std::move(p));
  }
  // As the caller named them (bowl, not BowlLarge): matched by position.
  std::vector<bool> used(r.placed.size(), false);
  for (const auto& g : am.ignored)
    for (size_t i = 0; i < r.placed.size(); ++i)
      if (!used[i] && r.placed[i].x == g.x && r.placed[i].y == g.y) {
        used[i] = true;
        break;
      }
  for (size_t i = 0; i < r.placed.size(); ++i)
    if (used[i]) a.ignored.push_back(r.placed[i]);
  a.has_keepout = true;
  a.footprint = am.footprint;
  a.keepout = std::move(am.keepout);
  a.surface_box = arrangement_.surface_box(r.key);
  // The arrangement stores no surface name; the thesis model of the type knows where it
  // goes (a type may have an arrangement model and no thesis one: then it stays unknown).
  try {
    const std::string t = thesis_.resolve_type(a.type, r.key, Role::Destination).type;
    a.surface = thesis_.symbolic_location(t, r.key, Role::Destination);
  } catch (const Error& e) {
    if (e.kind() != Error::Kind::NotFound) throw;
  }
  return a;
}

}  // namespace placekb::learner
