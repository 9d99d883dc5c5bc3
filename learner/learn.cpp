#include "learner/learn.h"

#include "learner/arrangement.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <map>
#include <set>
#include <thread>
#include <tuple>

#include "base/geometry.h"
#include "base/interrupt.h"
#include "db/placements.h"
#include "db/surfaces.h"
#include "learner/gmm.h"
#include "learner/outside.h"
#include "learner/parallel.h"
#include "learner/silhouette.h"
#include "learner/vonmises.h"

namespace placekb::learner {

namespace {

// Inputs below this many samples fit with single-threaded loops (see parallel.h), so
// several of them can be fitted at once instead.
constexpr size_t kSmallModel = 2'000;

struct Row {
  double x, y, yaw;
  auto operator<=>(const Row&) const = default;
};

using TypeKey = std::pair<Key, std::string>;

// The most frequent name, ties to the smallest name; nullopt for no names.
std::optional<std::string> mode(const std::map<std::string, int>& counts) {
  std::optional<std::string> best;
  int best_n = 0;
  for (const auto& [name, n] : counts) {  // std::map iterates in name order
    if (n > best_n) {
      best = name;
      best_n = n;
    }
  }
  return best;
}

// FNV-1a, 64 bit: stable across runs and platforms, unlike std::hash.
std::string fnv1a_hex(std::string_view s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

std::optional<double> valid_silhouette(const Points& X, const std::vector<int>& labels, int k) {
  std::vector<int> count(static_cast<size_t>(k), 0);
  for (int l : labels) ++count[static_cast<size_t>(l)];
  int distinct =
      static_cast<int>(std::count_if(count.begin(), count.end(), [](int c) { return c > 0; }));
  if (distinct < 2 || distinct > X.rows() - 1) return std::nullopt;
  return silhouette_score(X, labels);
}

void check_options(const LearnOptions& o) {
  if (o.frame != "map" && o.frame != "surface")
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("frame must be map or surface, not '{}'", o.frame));
  if (o.max_components < 1)
    throw Error(Error::Kind::InvalidArgument, "max-components must be at least 1");
  if (o.min_samples < 1)
    throw Error(Error::Kind::InvalidArgument, "min-samples must be at least 1");
  if (o.storage_components < 0)
    throw Error(Error::Kind::InvalidArgument, "storage components must be >= 0");
}

// The inputs of one (key, type, role) model after frame selection.
struct Input {
  Key key;
  std::string type;
  Role role;
  std::string frame;      // "map", or "surface" (destination models only)
  std::vector<Row> rows;  // sorted
  std::optional<std::string> surface, symbolic;
};

std::string fingerprint(const Input& in, const LearnOptions& o) {
  const int fixed = in.role == Role::Storage ? o.storage_components : 0;
  std::string s = fmt::format("placekb-learn/1|{}|{}|{}|{}|{}|{}|{}|{}|", role_name(in.role),
                              fixed > 0 ? "fixed" : criterion_name(o.criterion),
                              fixed > 0 ? fixed : o.max_components, o.seed, in.frame,
                              in.surface.value_or("-"), in.symbolic.value_or("-"), in.rows.size());
  for (const Row& r : in.rows) s += fmt::format("{:.17g},{:.17g},{:.17g};", r.x, r.y, r.yaw);
  return fnv1a_hex(s);
}

// One complete placement as learning sees it.
struct Sample {
  std::optional<std::string> loc[2];  // [0] storage (from), [1] destination (to)
  std::optional<Row> map[2], surface[2];
};

std::optional<Row> to_row(const std::optional<Pose2D>& p) {
  return p ? std::optional<Row>(Row{p->x, p->y, p->yaw}) : std::nullopt;
}

std::optional<std::string> owned(const std::optional<std::string_view>& s) {
  return s ? std::optional<std::string>(*s) : std::nullopt;
}

// Collects the model inputs of every qualifying (key, type, role); the ones with too few
// rows and the rows without a surface frame go into the report.
std::vector<Input> collect(const db::Store& store, const LearnOptions& o, LearnReport& report,
                           const std::set<int64_t>& exclude) {
  // Byte-wise key order (db::for_each_complete_placement), like std::string's, so models
  // come out in the same order as a std::map over (key, type) would give.
  std::vector<std::pair<TypeKey, std::vector<Sample>>> groups;
  std::map<std::pair<std::string, std::string>, std::map<std::string, int>> storage_counts;
  db::for_each_complete_placement(store, [&](const db::CompletePlacement& p) {
    if (exclude.count(p.pk)) return;
    bool same = !groups.empty();
    if (same) {
      const auto& [k, t] = groups.back().first;
      same = p.kitchen == k.kitchen && p.human == k.human && p.context == k.context &&
             p.table == k.table && p.type == t;
    }
    if (!same) {
      groups.push_back({{Key{std::string(p.kitchen), std::string(p.human), std::string(p.context),
                             std::string(p.table)},
                         std::string(p.type)},
                        {}});
    }
    Sample smp;
    smp.loc[0] = owned(p.from_location);
    smp.loc[1] = owned(p.to_location);
    smp.map[0] = to_row(p.from);
    smp.map[1] = to_row(p.to);
    smp.surface[0] = to_row(p.from_surface);
    smp.surface[1] = to_row(p.to_surface);
    const TypeKey& tk = groups.back().first;
    if (smp.loc[0]) ++storage_counts[{tk.first.kitchen, tk.second}][*smp.loc[0]];
    groups.back().second.push_back(std::move(smp));
  });
  // Surface poses from the `surfaces` table, for rows stored before their surface was
  // known (a CSV imported before `surface set`).
  std::map<std::pair<std::string, std::string>, std::optional<Pose2D>> surface_poses;
  auto surface_pose = [&](const std::string& kitchen, const std::string& name) {
    auto k = std::make_pair(kitchen, name);
    auto it = surface_poses.find(k);
    if (it == surface_poses.end())
      it = surface_poses.emplace(k, db::surface_pose(store, kitchen, name)).first;
    return it->second;
  };
  std::map<std::pair<std::string, std::string>, int> unknown;  // (kitchen, surface) -> rows
  std::vector<Input> out;
  for (const auto& [tk, rows] : groups) {
    for (Role role : {Role::Storage, Role::Destination}) {
      const int r = role == Role::Storage ? 0 : 1;
      std::map<std::string, int> here;
      for (const Sample& p : rows) {
        if (p.loc[r]) ++here[*p.loc[r]];
      }
      // Storage surfaces are drawers and shelves: storage models stay in the map frame.
      const bool surface_frame = o.frame == "surface" && role == Role::Destination;
      Input in{tk.first, tk.second,    role,        surface_frame ? "surface" : "map",
               {},       std::nullopt, std::nullopt};
      in.symbolic = r == 0 ? mode(storage_counts[{tk.first.kitchen, tk.second}]) : mode(here);
      if (surface_frame) in.surface = mode(here);
      for (const Sample& p : rows) {
        if (!surface_frame) {
          if (p.map[r]) in.rows.push_back(*p.map[r]);
          continue;
        }
        if (p.loc[r] != in.surface) continue;
        if (p.surface[r]) {
          in.rows.push_back(*p.surface[r]);
        } else if (p.map[r]) {
          if (auto sp = surface_pose(tk.first.kitchen, *in.surface)) {
            const Pose2D rel = to_surface_frame({p.map[r]->x, p.map[r]->y, p.map[r]->yaw}, *sp);
            in.rows.push_back({rel.x, rel.y, rel.yaw});
          } else {
            ++unknown[{tk.first.kitchen, *in.surface}];
          }
        }
      }
      if (static_cast<int>(in.rows.size()) < o.min_samples) {
        if (!in.rows.empty())
          report.skipped.push_back({in.key, in.type, in.role, static_cast<int>(in.rows.size())});
        continue;
      }
      std::sort(in.rows.begin(), in.rows.end());
      out.push_back(std::move(in));
    }
  }
  for (const auto& [ks, n] : unknown) report.unknown_surfaces.push_back({ks.first, ks.second, n});
  return out;
}

std::string key_text(const Key& k) {
  return fmt::format("{}/{}/{}/{}", k.kitchen, k.human, k.context, k.table);
}

// "learn would remove 2 models ...": the refusal without opts.replace, one line.
std::string refusal(const std::vector<ModelRef>& models, const LearnOptions& o) {
  std::string list;
  const Key* last = nullptr;
  for (const auto& m : models) {
    if (!last || !(*last == m.key)) {
      list += fmt::format("{}{}: ", last ? "; " : "", key_text(m.key));
      last = &m.key;
    } else {
      list += ", ";
    }
    list += fmt::format("{} {} ({} usable)", m.type, role_name(m.role), m.n);
  }
  return fmt::format(
      "learn would remove {} model{} that now {} fewer than {} usable placements (min-samples): "
      "{}. Nothing was changed; pass --replace (Prolog: replace(true)) to remove {}",
      models.size(), models.size() == 1 ? "" : "s", models.size() == 1 ? "has" : "have",
      o.min_samples, list, models.size() == 1 ? "it" : "them");
}

ModelSummary summarise(const Model& m, bool refit) {
  ModelSummary s{m.key,
                 m.type,
                 m.role,
                 m.n,
                 static_cast<int>(m.components.size()),
                 m.score,
                 m.bic,
                 m.log_likelihood,
                 m.symbolic_location,
                 {},
                 refit};
  for (const auto& c : m.components) s.weights.push_back(c.weight);
  return s;
}

}  // namespace

Model fit_model(const Points& X, std::span<const double> yaws, const LearnOptions& o, int fixed_k) {
  Model m;
  m.n = static_cast<int>(X.rows());
  GmmOptions go;
  go.seed = o.seed;
  GmmFit fit;
  if (fixed_k > 0) {
    m.criterion = "fixed";
    int k = std::min(fixed_k, m.n);
    fit = fit_gmm(X, k, go);
    if (k >= 2) m.score = valid_silhouette(X, fit.labels, k);
  } else {
    SelectOptions so;
    so.criterion = o.criterion;
    so.max_components = o.max_components;
    so.seed = o.seed;
    so.gmm = go;
    m.criterion = criterion_name(o.criterion);
    Selection sel = select_components(X, so);
    if (o.criterion == Criterion::Bic && sel.fit) {
      fit = std::move(*sel.fit);
      if (sel.k >= 2) m.score = valid_silhouette(X, fit.labels, sel.k);
    } else if (!sel.labels.empty()) {
      // EM from the k-means solution the selection kept (n_init restarts), a better
      // start than scikit-learn's single k-means run.
      fit = fit_gmm(X, sel.labels, sel.k, go);
      m.score = sel.silhouette;
    } else {
      fit = fit_gmm(X, 1, go);  // too few points for any silhouette candidate
    }
  }
  const int k = fit.mixture.k();
  m.log_likelihood = fit.mean_log_likelihood;
  m.bic = bic(fit.mean_log_likelihood, static_cast<size_t>(m.n), k);
  for (int c = 0; c < k; ++c) {
    const Gaussian& g = fit.mixture.components[static_cast<size_t>(c)];
    std::vector<double> assigned;
    for (size_t i = 0; i < fit.labels.size(); ++i)
      if (fit.labels[i] == c) assigned.push_back(yaws[i]);
    VonMises vm = fit_von_mises(assigned);
    Component comp;
    static_cast<Gaussian&>(comp) = g;
    comp.yaw_mu = vm.mu;
    comp.yaw_kappa = vm.kappa;
    comp.yaw_var = vm.var;
    comp.n = vm.n;
    m.components.push_back(comp);
  }
  std::sort(m.components.begin(), m.components.end(), [](const Component& a, const Component& b) {
    return std::tie(a.mean.x(), a.mean.y()) < std::tie(b.mean.x(), b.mean.y());
  });
  for (size_t c = 0; c < m.components.size(); ++c) m.components[c].index = static_cast<int>(c);
  return m;
}

std::vector<Relation> compute_relations(const Key& key, const std::vector<Model>& destination) {
  std::vector<Relation> out;
  for (const Model& a : destination) {
    for (const Model& b : destination) {
      if (a.type == b.type || b.components.empty()) continue;
      for (const Component& ca : a.components) {
        const Component* best = nullptr;
        double bd = 0;
        for (const Component& cb : b.components) {
          double d = (ca.mean - cb.mean).norm();
          if (!best || d < bd) {
            best = &cb;
            bd = d;
          }
        }
        out.push_back({key, a.type, ca.index, b.type, best->index, bd});
      }
    }
  }
  return out;
}

namespace {

// The fingerprints of the thesis-model inputs: what a writer compares under its lock.
std::vector<std::string> input_fingerprints(const std::vector<Input>& inputs,
                                            const LearnOptions& o) {
  std::vector<std::string> f;
  for (const Input& in : inputs) f.push_back(fingerprint(in, o));
  return f;
}

// One attempt: fit from what is stored now, then take the write lock and write, unless the
// placements changed in between (another connection's ingest or import): then nothing is
// written and `changed` is set, so the caller fits again.
LearnReport learn_once(const db::Store& store, const LearnOptions& o, bool& changed) {
  changed = false;
  const db::ChangeStamp before = store.change_stamp();
  LearnReport report;
  report.placements = db::count_placements(store);
  // SPEC §11: placements outside their surface's stored extent are named, and left out
  // unless asked for.
  const OutsideCheck outside = check_outside(store);
  report.outside = outside.rows;
  report.outside_checked = outside.surfaces > 0;
  const std::set<int64_t> exclude = o.include_outside ? std::set<int64_t>{} : outside.pks();
  const std::vector<Input> inputs = collect(store, o, report, exclude);

  std::map<std::tuple<Key, std::string, Role>, Model> stored;
  for (Model& m : load_models(store))
    stored.emplace(std::tuple{m.key, m.type, m.role}, std::move(m));

  // Fit first, write afterwards: the write lock is held only for the writes.
  std::vector<std::pair<Model, bool>> results;  // model, refit
  std::vector<size_t> jobs;                     // indices into inputs/results to fit
  std::vector<std::string> fingerprints;
  std::set<std::tuple<Key, std::string, Role>> kept;
  std::set<Key> keys;
  bool small = true;  // every input small enough that its own loops stay single-threaded
  for (size_t i = 0; i < inputs.size(); ++i) {
    const Input& in = inputs[i];
    auto id = std::tuple{in.key, in.type, in.role};
    kept.insert(id);
    keys.insert(in.key);
    fingerprints.push_back(fingerprint(in, o));
    auto it = stored.find(id);
    bool refit = o.force || it == stored.end() || it->second.fingerprint != fingerprints.back();
    results.emplace_back(refit ? Model{} : it->second, refit);
    if (refit) jobs.push_back(i);
    small = small && in.rows.size() < kSmallModel;
  }
  // Models that no longer qualify are removed only when asked for, before any fitting.
  for (const auto& [id, m] : stored) {
    if (kept.count(id)) continue;
    int n = 0;
    for (const auto& sk : report.skipped)
      if (sk.key == m.key && sk.type == m.type && sk.role == m.role) n = sk.n;
    report.removed_models.push_back({m.key, m.type, m.role, n});
  }
  if (!report.removed_models.empty() && !o.replace)
    throw Error(Error::Kind::Conflict, refusal(report.removed_models, o));
  // Models are independent and each is seeded by o.seed alone, so fitting them on both
  // cores gives the same models as one after the other.
  std::vector<std::exception_ptr> errors(jobs.size());
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t j; (j = next.fetch_add(1)) < jobs.size();) {
      try {
        check_interrupt();  // SIGINT/SIGTERM in the CLI: stop before the next fit
        const Input& in = inputs[jobs[j]];
        Points X(static_cast<Eigen::Index>(in.rows.size()), 2);
        std::vector<double> yaws(in.rows.size());
        for (size_t i = 0; i < in.rows.size(); ++i) {
          X(static_cast<Eigen::Index>(i), 0) = in.rows[i].x;
          X(static_cast<Eigen::Index>(i), 1) = in.rows[i].y;
          yaws[i] = in.rows[i].yaw;
        }
        Model m = fit_model(X, yaws, o, in.role == Role::Storage ? o.storage_components : 0);
        m.key = in.key;
        m.type = in.type;
        m.role = in.role;
        m.frame = in.frame;
        m.surface = in.surface;
        m.fingerprint = fingerprints[jobs[j]];
        m.symbolic_location = in.symbolic;
        results[jobs[j]].first = std::move(m);
      } catch (...) {
        errors[j] = std::current_exception();
      }
    }
  };
  {
    std::vector<std::jthread> helpers;
    if (small && jobs.size() > 1)
      for (int t = 1; t < learner_threads(); ++t) helpers.emplace_back(worker);
    worker();
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  for (const auto& [m, refit] : results) {
    (refit ? report.refit : report.reused)++;
    report.models.push_back(summarise(m, refit));
  }
  // The arrangement model (SPEC §8) is refitted with the models it is derived from.
  std::optional<ArrangementFits> arrangement;
  if (o.arrangement && (report.refit > 0 || !report.removed_models.empty() || o.force ||
                        arrangement_keys(store).empty())) {
    ArrangementOptions ao;
    ao.seed = o.seed;
    arrangement = fit_arrangements(read_arrangement_inputs(store, exclude), ao);
  }

  if (o.after_fit) o.after_fit();
  db::Transaction tx(store);
  if (store.change_stamp().data_version != before.data_version) {
    // Someone committed since the reads: write only if what was fitted is still stored.
    LearnReport again;
    const std::set<int64_t> now_out =
        o.include_outside ? std::set<int64_t>{} : check_outside(store).pks();
    const auto now = collect(store, o, again, now_out);
    if (input_fingerprints(now, o) != fingerprints ||
        (arrangement && read_arrangement_inputs(store, now_out) != arrangement->inputs)) {
      changed = true;
      return report;  // the transaction rolls back unwritten
    }
  }
  std::map<Key, std::vector<Model>> destinations;
  for (auto& [m, refit] : results) {
    if (refit) save_model(store, m);
    if (m.role == Role::Destination) destinations[m.key].push_back(std::move(m));
  }
  for (const auto& [id, m] : stored) {
    if (kept.count(id)) continue;
    delete_model(store, m.key, m.type, m.role);
    ++report.removed;
    keys.insert(m.key);  // clear its relations below if the key has nothing left
  }
  for (const Key& key : keys) {
    auto rel = compute_relations(key, destinations[key]);
    report.relations += rel.size();
    replace_relations(store, key, rel);
  }
  if (arrangement) {
    save_arrangements(store, *arrangement);
    report.arrangements = arrangement->fitted;
  }
  tx.commit();
  return report;
}

}  // namespace

LearnReport learn(const db::Store& store, const LearnOptions& o) {
  check_options(o);
  // Fitting takes far longer than writing; an ingest that lands meanwhile is picked up by
  // fitting again, and one that keeps landing faster than a fit is refused with a reason.
  constexpr int kAttempts = 3;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    bool changed = false;
    LearnReport r = learn_once(store, o, changed);
    if (!changed) {
      r.attempts = attempt + 1;
      return r;
    }
  }
  throw Error(Error::Kind::Conflict,
              fmt::format("the placements changed during each of {} fits (another process is "
                          "ingesting): nothing was learned; run learn again when it is done",
                          kAttempts));
}

}  // namespace placekb::learner
