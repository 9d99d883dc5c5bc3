// `placekb learn [--criterion silhouette|bic] [--max-components N] [--min-samples N]
// [--seed S] [--frame map|surface] [--storage-components N] [--force] [--json]`:
// fits (or reuses, when the input is unchanged) one model per key, type and role (SPEC §4)
// and prints a summary table ending in "N refit, M reused".
#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "cli/command.h"
#include "cli/json.h"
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

void print_json(const learner::LearnReport& r) {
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
  fmt::print("\n],\"refit\":{},\"reused\":{},\"removed\":{},\"relations\":{}}}\n", r.refit,
             r.reused, r.removed, r.relations);
}

void print_table(const learner::LearnReport& r) {
  size_t wk = 3, wt = 4;
  for (const auto& m : r.models) {
    wk = std::max(wk, key_text(m.key).size());
    wt = std::max(wt, m.type.size());
  }
  fmt::print("{:<{}}  {:<11}  {:<{}}  {:>4}  {:>2}  {:>7}  {:>9}  {}\n", "key", wk, "role", "type",
             wt, "n", "k", "score", "loglik", "");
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
          ->check(CLI::PositiveNumber);
      sub.add_option("--min-samples", a->opts.min_samples,
                     "fewest complete placements for a model (default 10)")
          ->check(CLI::PositiveNumber);
      sub.add_option("--seed", a->opts.seed, "random seed of k-means (default 0)");
      sub.add_option("--frame", a->opts.frame, "map (default) or surface")
          ->check(CLI::IsMember({"map", "surface"}));
      sub.add_option("--storage-components", a->opts.storage_components,
                     "components of storage models (default 1; 0 = choose by criterion)")
          ->check(CLI::NonNegativeNumber);
      sub.add_flag("--force", a->opts.force, "refit even unchanged models");
      sub.add_flag("--json", a->json, "print the summary as JSON");
      return [a](const cli::Context& ctx) {
        a->opts.criterion = learner::parse_criterion(a->criterion);
        auto store = cli::open_store(ctx.db_path, cli::Access::Write);
        // Episodes that were ingested without their placements get them first.
        reasoner::refresh_placements(store);
        learner::LearnReport r = learner::learn(store, a->opts);
        if (a->json)
          print_json(r);
        else
          print_table(r);
        return 0;
      };
    }};

}  // namespace
