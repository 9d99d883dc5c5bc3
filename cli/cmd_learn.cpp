// `placekb learn [--criterion silhouette|bic] [--max-components N] [--min-samples N]
// [--seed S] [--frame map|surface] [--storage-components N] [--force] [--replace] [--json]`:
// fits (or reuses, when the input is unchanged) one model per key, type and role (SPEC §4)
// and prints a summary table ending in "N refit, M reused", then what was not learned and
// why: incomplete placements (no pose, no surface), types with too few placements,
// placements whose surface frame is unknown. Models that no longer qualify are removed
// only with --replace (else learn refuses and names them, SPEC §11).
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <string>

#include "cli/command.h"
#include "cli/json.h"
#include "cli/validators.h"
#include "db/store.h"
#include "learner/learn.h"
#include "reasoner/placements.h"

namespace {

using placekb::cli::json_number;
using placekb::cli::json_string;

using namespace placekb;

std::string key_text(const learner::Key& k) {
  return fmt::format("{}/{}/{}/{}", k.kitchen, k.human, k.context, k.table);
}

std::string json_refs(const std::vector<learner::ModelRef>& refs) {
  std::string out = "[";
  for (size_t i = 0; i < refs.size(); ++i) {
    const auto& m = refs[i];
    out += fmt::format(
        "{}{{\"kitchen\":{},\"human\":{},\"context\":{},\"table\":{},\"type\":{},"
        "\"role\":{},\"n\":{}}}",
        i ? "," : "", json_string(m.key.kitchen), json_string(m.key.human),
        json_string(m.key.context), json_string(m.key.table), json_string(m.type),
        json_string(learner::role_name(m.role)), m.n);
  }
  return out + "]";
}

void print_json(const learner::LearnReport& r, bool included) {
  fmt::print("{{\"models\":[");
  for (size_t i = 0; i < r.models.size(); ++i) {
    const auto& m = r.models[i];
    fmt::print(
        "{}\n{{\"kitchen\":{},\"human\":{},\"context\":{},\"table\":{},\"type\":{},\"role\":{},"
        "\"n\":{},\"k\":{},\"score\":{},\"bic\":{},\"log_likelihood\":{},"
        "\"symbolic_location\":{},\"weights\":[{}],\"refit\":{}}}",
        i ? "," : "", json_string(m.key.kitchen), json_string(m.key.human),
        json_string(m.key.context), json_string(m.key.table), json_string(m.type),
        json_string(learner::role_name(m.role)), m.n, m.k, json_number(m.score), json_number(m.bic),
        json_number(m.log_likelihood),
        m.symbolic_location ? json_string(*m.symbolic_location) : "null", fmt::join(m.weights, ","),
        m.refit ? "true" : "false");
  }
  const auto& p = r.placements;
  std::string unknown = "[";
  for (size_t i = 0; i < r.unknown_surfaces.size(); ++i) {
    const auto& u = r.unknown_surfaces[i];
    unknown += fmt::format("{}{{\"kitchen\":{},\"surface\":{},\"placements\":{}}}", i ? "," : "",
                           json_string(u.kitchen), json_string(u.surface), u.rows);
  }
  unknown += "]";
  std::string outside = "[";
  for (size_t i = 0; i < r.outside.size(); ++i) {
    const auto& u = r.outside[i];
    outside += fmt::format(
        "{}{{\"source\":{},\"line\":{},\"episode\":{},\"type\":{},\"end\":{},\"surface\":{},"
        "\"x\":{},\"y\":{},\"beyond\":{}}}",
        i ? "," : "", json_string(u.source),
        u.source_row ? std::to_string(*u.source_row) : std::string("null"),
        u.episode.empty() ? std::string("null") : json_string(u.episode), json_string(u.type),
        json_string(u.destination ? "destination" : "storage"), json_string(u.surface),
        json_number(u.x), json_number(u.y), json_number(u.beyond));
  }
  outside += "]";
  fmt::print(
      "\n],\"refit\":{},\"reused\":{},\"removed\":{},\"relations\":{},"
      "\"placements\":{{\"total\":{},\"complete\":{},\"incomplete\":{},\"no_pose\":{},"
      "\"no_surface\":{}}},\"skipped\":{},\"removed_models\":{},\"unknown_surfaces\":{},"
      "\"outside\":{},\"outside_checked\":{},\"outside_included\":{}}}\n",
      r.refit, r.reused, r.removed, r.relations, p.total, p.complete, p.total - p.complete,
      p.no_pose, p.no_surface, json_refs(r.skipped), json_refs(r.removed_models), unknown, outside,
      r.outside_checked ? "true" : "false", r.outside.empty() || !included ? "false" : "true");
}

// What was not learned, and why (after the table).
void print_notes(const learner::LearnReport& r, const learner::LearnOptions& o) {
  const auto& p = r.placements;
  const int64_t incomplete = p.total - p.complete;
  fmt::print("placements: {} complete, {} incomplete", p.complete, incomplete);
  if (incomplete > 0)
    fmt::print(
        " ({} without a pose, {} without a surface; incomplete placements are not "
        "learned from)",
        p.no_pose, p.no_surface);
  fmt::print("\n");
  for (const auto& u : r.unknown_surfaces)
    fmt::print(
        "left out: {} destination placements on {} (kitchen {}): the surface's pose is unknown, "
        "so --frame surface cannot place them (placekb surface set {} {} ...)\n",
        u.rows, u.surface, u.kitchen, u.kitchen, u.surface);
  if (!r.outside_checked && p.complete > 0)
    fmt::print(
        "not checked: no surface extent is stored, so placements were not checked against "
        "their surfaces (placekb surface set KITCHEN NAME ...)\n");
  if (!r.outside.empty())
    fmt::print("{} {} placement end(s) outside their surface's stored extent{}:{}\n",
               o.include_outside ? "learned from (--include-outside)" : "left out:",
               r.outside.size(), o.include_outside ? "" : " (--include-outside learns from them)",
               learner::describe_outside(r.outside, 20));
  // Skipped models, one line per key (they come in key order).
  for (size_t i = 0; i < r.skipped.size(); ++i) {
    const auto& m = r.skipped[i];
    if (i == 0 || !(r.skipped[i - 1].key == m.key))
      fmt::print("{}skipped under {}, fewer than {} usable placements (--min-samples):",
                 i ? "\n" : "", key_text(m.key), o.min_samples);
    else
      fmt::print(",");
    fmt::print(" {} {} ({})", m.type, learner::role_name(m.role), m.n);
    if (i + 1 == r.skipped.size()) fmt::print("\n");
  }
  for (const auto& m : r.removed_models)
    fmt::print("removed: {} {} {} (now {} usable placements)\n", key_text(m.key), m.type,
               learner::role_name(m.role), m.n);
  if (r.models.empty()) {
    fmt::print("no model was fitted: {}\n",
               p.total == 0      ? "the store holds no placements (ingest or import-csv first)"
               : p.complete == 0 ? "no placement is complete"
                                 : "no type has enough usable placements");
  }
}

void print_table(const learner::LearnReport& r) {
  size_t wk = 3, wt = 4;
  for (const auto& m : r.models) {
    wk = std::max(wk, key_text(m.key).size());
    wt = std::max(wt, m.type.size());
  }
  if (!r.models.empty())  // no header over an empty table: the notes below say why
    fmt::print("{:<{}}  {:<11}  {:<{}}  {:>4}  {:>2}  {:>7}  {:>9}  {}\n", "key", wk, "role",
               "type", wt, "n", "k", "score", "loglik", "");
  for (const auto& m : r.models) {
    fmt::print("{:<{}}  {:<11}  {:<{}}  {:>4}  {:>2}  {:>7}  {:>9}  {}\n", key_text(m.key), wk,
               learner::role_name(m.role), m.type, wt, m.n, m.k,
               m.score ? fmt::format("{:.4f}", *m.score) : "-",
               m.log_likelihood ? fmt::format("{:.4f}", *m.log_likelihood) : "-",
               m.refit ? "refit" : "reused");
  }
  fmt::print("{} refit, {} reused", r.refit, r.reused);
  if (r.removed) fmt::print(", {} removed", r.removed);
  fmt::print("; {} relations\n", r.relations);
}

const cli::Registrar reg{
    "learn", "Fit placement models (Gaussian mixtures + von Mises) from the stored placements",
    [](CLI::App& sub) {
      struct Args {
        std::string criterion = "silhouette";
        learner::LearnOptions opts;
        bool json = false;
      };
      auto a = std::make_shared<Args>();
      sub.add_option("--criterion", a->criterion, "silhouette (default) or bic")
          ->check(CLI::IsMember({"silhouette", "bic"}));
      sub.add_option("--max-components", a->opts.max_components, "largest k tried (default 9)")
          ->check(cli::int_range(1, cli::kMaxComponentsLimit));
      sub.add_option("--min-samples", a->opts.min_samples,
                     "fewest complete placements for a model (default 10)")
          ->check(cli::int_range(1, std::numeric_limits<int>::max()));
      sub.add_option("--seed", a->opts.seed, "random seed of k-means (default 0)")
          ->check(cli::seed_range());
      sub.add_option("--frame", a->opts.frame, "map (default) or surface")
          ->check(CLI::IsMember({"map", "surface"}));
      sub.add_option("--storage-components", a->opts.storage_components,
                     "components of storage models (default 1; 0 = choose by criterion)")
          ->check(cli::int_range(0, cli::kMaxComponentsLimit));
      sub.add_flag("--force", a->opts.force, "refit even unchanged models");
      sub.add_flag("--replace", a->opts.replace,
                   "remove the models that no longer have enough placements (else learn "
                   "refuses and names them)");
      sub.add_flag("--include-outside", a->opts.include_outside,
                   "also learn from placements outside their surface's stored extent (by "
                   "default they are left out and named)");
      sub.add_flag("--json", a->json, "print the summary as JSON");
      return [a](const cli::Context& ctx) {
        a->opts.criterion = learner::parse_criterion(a->criterion);
        auto store = cli::open_store(ctx.db_path, cli::Access::Write);
        // Episodes that were ingested without their placements get them first.
        reasoner::refresh_placements(store);
        learner::LearnReport r = learner::learn(store, a->opts);
        if (a->json) {
          print_json(r, a->opts.include_outside);
        } else {
          print_table(r);
          print_notes(r, a->opts);
        }
        return 0;
      };
    }};

}  // namespace
