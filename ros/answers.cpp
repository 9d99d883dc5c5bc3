#include "ros/answers.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "base/error.h"
#include "db/store.h"
#include "learner/model.h"
#include "learner/placement_query.h"
#include "learner/vonmises.h"

namespace placekb::ros_node {

using learner::Key;
using learner::Role;

struct Answerer::Impl {
  Impl(db::Store s, Logger l, bool arr)
      : store(std::move(s)), engine(store), log(std::move(l)), use_arrangement(arr) {}

  CostmapResponse costmap(const CostmapRequest& req);
  std::string symbolic_location(const SymbolicLocationRequest& req);
  // The key a request names: a field naming no stored value falls back to the only
  // stored one (logged), else fails listing them.
  Key key(const std::string& kitchen, const std::string& human, const std::string& context,
          const std::string& table);
  void revalidate();
  double learned_weight(const Key& key, const std::string& type, Role role, int index);
  void log_once(LogLevel level, const std::string& msg);

  db::Store store;
  learner::PlacementEngine engine;
  Logger log;
  bool use_arrangement = false;
  db::ChangeStamp seen;
  bool loaded = false;
  std::vector<Key> keys;
  // The learned weights by (key, type, role), by component index.
  std::map<std::tuple<Key, std::string, Role>, std::map<int, double>> weights;
  std::set<std::string> logged;
};

std::unique_ptr<Answerer> Answerer::open(const std::string& path, Logger log,
                                         const std::string& model) {
  check_model_option(model);
  db::OpenOptions oo;
  oo.read_only = true;  // SQLITE_OPEN_READONLY (mode=ro), not immutable
  oo.create = false;
  return std::unique_ptr<Answerer>(new Answerer(
      std::make_unique<Impl>(db::Store::open(path, oo), std::move(log), model == "arrangement")));
}

Answerer::Answerer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Answerer::~Answerer() = default;

CostmapResponse Answerer::costmap(const CostmapRequest& req) {
  return impl_->costmap(req);
}

std::string Answerer::symbolic_location(const SymbolicLocationRequest& req) {
  return impl_->symbolic_location(req);
}

void check_model_option(const std::string& model) {
  if (model == "thesis" || model == "arrangement") return;
  throw Error(Error::Kind::InvalidArgument,
              fmt::format("unknown ~model '{}': expected thesis or arrangement", model));
}

double box_side(double a, double b, double d) {
  // The reference: 2 * sqrt(singular values) * 7, then the larger of the two on both
  // sides. For a symmetric positive definite matrix the singular values are the
  // eigenvalues.
  const double lmax = 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + b * b);
  return 14.0 * std::sqrt(std::max(lmax, 0.0));
}

void Answerer::Impl::log_once(LogLevel level, const std::string& msg) {
  if (log && logged.insert(msg).second) log(level, msg);
}

void Answerer::Impl::revalidate() {
  const db::ChangeStamp now = store.change_stamp();
  if (loaded && now == seen) return;
  keys = learner::stored_keys(store);
  weights.clear();
  for (const auto& m : learner::load_models(store)) {
    auto& w = weights[std::make_tuple(m.key, m.type, m.role)];
    for (const auto& c : m.components) w[c.index] = c.weight;
  }
  seen = now;
  loaded = true;
  logged.clear();  // a relearned store may change what falls back
}

Key Answerer::Impl::key(const std::string& kitchen, const std::string& human,
                        const std::string& context, const std::string& table) {
  revalidate();
  if (keys.empty())
    throw Error(
        Error::Kind::NotFound,
        fmt::format("the store '{}' has no learned models (run placekb learn)", store.path()));
  struct Part {
    const char* name;
    const char* field;  // the request's field
    std::string Key::*member;
    const std::string& asked;
  };
  const Part parts[] = {{"kitchen", "kitchen", &Key::kitchen, kitchen},
                        {"human", "name", &Key::human, human},
                        {"context", "context", &Key::context, context},
                        {"table", "table_id", &Key::table, table}};
  std::vector<Key> cand = keys;
  for (const auto& part : parts) {
    std::set<std::string> values;
    for (const auto& k : cand) values.insert(k.*part.member);
    std::string chosen = part.asked;
    if (!values.count(part.asked)) {
      if (values.size() != 1)
        throw Error(Error::Kind::NotFound,
                    fmt::format("no stored {} '{}' ({}): choose one of {}", part.name, part.asked,
                                part.field, fmt::join(values, ", ")));
      chosen = *values.begin();
      log_once(LogLevel::Info,
               fmt::format("{} '{}' ({}) is not stored; using the only stored {}, '{}'", part.name,
                           part.asked, part.field, part.name, chosen));
    }
    std::erase_if(cand, [&](const Key& k) { return k.*part.member != chosen; });
  }
  return cand.front();
}

double Answerer::Impl::learned_weight(const Key& key, const std::string& type, Role role,
                                      int index) {
  auto it = weights.find(std::make_tuple(key, type, role));
  if (it != weights.end()) {
    auto w = it->second.find(index);
    if (w != it->second.end()) return w->second;
  }
  throw Error(Error::Kind::Internal,
              fmt::format("component {} of the {} model of {} is not in the store", index,
                          learner::role_name(role), type));
}

namespace {
// One component of an answer: mean, row-major covariance, weight, the reference's box,
// angles as (mean, variance).
void add_component(CostmapResponse& r, const learner::Component& c, double weight, double yaw_var) {
  r.means.push_back(c.mean.x());
  r.means.push_back(c.mean.y());
  r.covs.push_back(c.cov(0, 0));
  r.covs.push_back(c.cov(0, 1));
  r.covs.push_back(c.cov(1, 0));
  r.covs.push_back(c.cov(1, 1));
  r.weights.push_back(weight);
  const double side = box_side(c.cov(0, 0), 0.5 * (c.cov(0, 1) + c.cov(1, 0)), c.cov(1, 1));
  r.bottom_lefts.push_back({c.mean.x() - side / 2, c.mean.y() - side / 2, 0.0});
  r.widths.push_back(side);
  r.heights.push_back(side);
  r.angles.push_back(c.yaw_mu);
  r.angles.push_back(yaw_var);
}
}  // namespace

CostmapResponse Answerer::Impl::costmap(const CostmapRequest& req) {
  const size_t n = req.placed_types.size();
  if (req.placed_x.size() != n || req.placed_y.size() != n)
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("placed_x_object_positions, placed_y_object_positions and "
                            "placed_object_types must have the same length, not {}, {} and {}",
                            req.placed_x.size(), req.placed_y.size(), n));
  if (req.object_type.empty()) throw Error(Error::Kind::InvalidArgument, "object_type is empty");
  // One read transaction for the whole answer: every cache below sees one snapshot, and
  // their change checks cost a few hundred ns each instead of a transaction each.
  const db::ReadSnapshot snapshot(store);
  const Key k = key(req.kitchen, req.name, req.context, req.table_id);

  // The role, as the reference chooses it: the type's storage location (exactly) asks
  // for its storage costmap, any other location for its destination costmap.
  Role role = Role::Destination;
  if (!req.location.empty()) {
    try {
      if (engine.thesis().symbolic_location(req.object_type, k, Role::Storage) == req.location)
        role = Role::Storage;
    } catch (const Error&) {
      // No storage model: the destination query below says what is wrong, if anything.
    }
  }

  // ~model arrangement is the query's default choice (the arrangement where it has a
  // model of the type, else the thesis); ~model thesis pins the thesis model.
  learner::PlacementRequest q;
  q.type = req.object_type;
  q.key = k;
  q.role = role;
  q.model = use_arrangement ? learner::ModelChoice::Default : learner::ModelChoice::Thesis;
  q.weights = learner::Weights::Learned;
  if (role == Role::Destination) {  // the reference's storage costmap ignores them
    q.placed.reserve(n);
    // The service carries no yaw: positions only.
    for (size_t i = 0; i < n; ++i)
      q.placed.push_back({req.placed_types[i], req.placed_x[i], req.placed_y[i], std::nullopt});
  }
  const learner::PlacementAnswer a = engine.query(q);
  const bool arr = a.model == learner::AnsweringModel::Arrangement;
  if (use_arrangement && role == Role::Destination && !arr)
    log_once(LogLevel::Info,
             fmt::format("{} has no arrangement model under {}/{}/{}/{}; the thesis model answers",
                         req.object_type, k.kitchen, k.human, k.context, k.table));
  if (arr) {
    for (const auto& p : a.ignored)
      log_once(LogLevel::Warn,
               fmt::format("placed {} at ({:.3f}, {:.3f}) is at no learned seat "
                           "under {}/{}/{}/{}; it anchors nothing",
                           p.type, p.x, p.y, k.kitchen, k.human, k.context, k.table));
  } else {
    std::set<std::string> names;  // the thesis model ignores names without a model
    for (const auto& p : a.ignored) names.insert(p.type);
    for (const auto& name : names)
      log_once(LogLevel::Warn,
               fmt::format("placed type {} has no {} model under {}/{}/{}/{}; ignored", name,
                           learner::role_name(role), k.kitchen, k.human, k.context, k.table));
  }
  if (a.components.empty())
    throw Error(Error::Kind::NotFound, fmt::format("no costmap left for {}", req.object_type));

  CostmapResponse r;
  const size_t m = a.components.size();
  r.means.reserve(2 * m);
  r.covs.reserve(4 * m);
  r.weights.reserve(m);
  r.bottom_lefts.reserve(m);
  r.widths.reserve(m);
  r.heights.reserve(m);
  r.angles.reserve(2 * m);
  for (const auto& c : a.components) {
    if (arr) {
      // The arrangement's weights are the costmap's own (it has no fixed component list
      // to take learned weights from), and its yaw variance the wrapped-normal one of
      // kappa: -2 ln A1(kappa).
      const double var = -2 * std::log(std::max(learner::bessel_ratio_a1(c.yaw_kappa), 1e-300));
      add_component(r, c, c.weight, var);
    } else {
      add_component(r, c, learned_weight(a.key, a.type, a.role, c.index), c.yaw_var);
    }
  }
  return r;
}

std::string Answerer::Impl::symbolic_location(const SymbolicLocationRequest& req) {
  if (req.object_type.empty()) throw Error(Error::Kind::InvalidArgument, "object_type is empty");
  const db::ReadSnapshot snapshot(store);
  const Key k = key(req.kitchen, req.name, req.context, req.table_id);
  return engine.thesis().symbolic_location(req.object_type, k,
                                           req.storage ? Role::Storage : Role::Destination);
}

}  // namespace placekb::ros_node
