// `placekb evaluate [--json] [--runs 100] [--seats 4] [--seed S] [--objects bowl,spoon,cup]
//  [--footprints FILE] [--seats-from auto|generator|model] [--folds K] [--only fit|sim]`:
// (a) held-out log-likelihood of destination placements (leave-one-episode-out, or K-fold
// by rows for CSV imports) against a uniform-over-table baseline, with silhouette and BIC
// selection; (b) a seeded table-setting simulation (examples/set_table.pl's logic).
// See learner/evaluate.h and docs/evaluate.md.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>
#include <regex>

#include "cli/command.h"
#include "cli/costmap_options.h"
#include "cli/validators.h"
#include "db/placements.h"
#include "db/store.h"
#include "generator/generator.h"
#include "learner/evaluate.h"
#include "learner/footprint.h"

namespace {

using namespace placekb;

struct Options {
  bool json = false;
  learner::EvalOptions eval;
  std::string objects = "bowl,spoon,cup";
  std::string footprints;
  std::string seats_from = "auto";
  std::string only;
  std::string model = "both";
  cli::KeyOptions key;
};

// Stores whose episodes all carry the generator's family names hold generated data.
bool looks_generated(const db::Store& store) {
  auto st = store.prepare("SELECT name FROM episodes");
  static const std::regex family(
      "(human-muesli|rob-muesli|right_side_table_muesli|full_breakfast_setup)_[0-9]+");
  int n = 0;
  while (st.step()) {
    if (!std::regex_match(st.text(0), family)) return false;
    ++n;
  }
  return n > 0 && db::count_imported_placements(store) == 0;
}

std::vector<learner::SeatTruth> generator_seats() {
  std::vector<learner::SeatTruth> out;
  for (const auto& s : generator::seats()) out.push_back({s.name, s.x, s.y, s.facing});
  return out;
}

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{:.4f}", v) : "null";
}

std::string json_score(const learner::FitScore& s) {
  return fmt::format(
      R"({{"scored":{},"uniform":{},"silhouette":{},"bic":{},"silhouette_median":{},)"
      R"("bic_median":{},"silhouette_wins_pct":{},"bic_wins_pct":{},"silhouette_k":{},)"
      R"("bic_k":{},"arrangement":{},"arrangement_median":{},"arrangement_wins_pct":{}}})",
      s.scored, num(s.uniform), num(s.silhouette), num(s.bic), num(s.silhouette_median),
      num(s.bic_median), num(s.silhouette_wins), num(s.bic_wins), num(s.silhouette_k), num(s.bic_k),
      num(s.arrangement), num(s.arrangement_median), num(s.arrangement_wins));
}

void print_json(const learner::EvalReport& r) {
  std::string out = fmt::format("{{\"key\":{}", cli::json_key(r.key));
  if (r.fit) {
    const auto& f = *r.fit;
    out += fmt::format(R"(,"fit":{{"method":"{}","folds":{},"unscored":{},"boxes":{{)", f.method,
                       f.folds, f.unscored);
    bool first = true;
    for (const auto& [s, b] : f.boxes) {
      out += fmt::format(R"({}{}:{{"xmin":{},"ymin":{},"xmax":{},"ymax":{},"source":"{}"}})",
                         first ? "" : ",", cli::json_string(s), b.xmin, b.ymin, b.xmax, b.ymax,
                         f.box_source.at(s));
      first = false;
    }
    out += "},\"types\":{";
    first = true;
    for (const auto& [t, s] : f.types) {
      out += fmt::format("{}{}:{}", first ? "" : ",", cli::json_string(t), json_score(s));
      first = false;
    }
    out += fmt::format("}},\"overall\":{}}}", json_score(f.overall));
  }
  if (r.sim) {
    const auto& s = *r.sim;
    out += fmt::format(R"(,"simulation":{{"runs":{},"seats":{},"objects":[)", s.runs, s.seats);
    for (size_t i = 0; i < s.objects.size(); ++i)
      out += (i ? "," : "") + cli::json_string(s.objects[i]);
    out += fmt::format(R"(],"seats_source":"{}","seat_list":[)", s.seats_source);
    for (size_t i = 0; i < s.seat_list.size(); ++i) {
      const auto& t = s.seat_list[i];
      out += fmt::format(R"({}{{"name":{},"x":{},"y":{},"facing":{}}})", i ? "," : "",
                         cli::json_string(t.name), t.x, t.y, t.facing);
    }
    out += fmt::format(
        R"(],"table":{{"xmin":{},"ymin":{},"xmax":{},"ymax":{}}},"requested":{},"placed":{},)"
        R"("on_table":{},"on_table_pct":{},"spoons":{},"spoons_right":{},"spoon_right_pct":{},)"
        R"("overlap_pairs":{},"overlaps_per_run":{},"runs_with_overlap":{},"overlap_run_pct":{},)"
        R"("overlaps_by_pair":{{)",
        s.table.xmin, s.table.ymin, s.table.xmax, s.table.ymax, s.requested, s.placed, s.on_table,
        num(s.on_table_pct()), s.spoons, s.spoons_right, num(s.spoon_pct()), s.overlap_pairs,
        num(s.overlaps_per_run()), s.runs_with_overlap, num(s.overlap_run_pct()));
    bool first = true;
    for (const auto& [p, n] : s.overlaps_by_pair) {
      out += fmt::format("{}{}:{}", first ? "" : ",", cli::json_string(p), n);
      first = false;
    }
    out += "}}";
  }
  if (r.arrangement) {
    const auto& a = *r.arrangement;
    out += fmt::format(R"(,"arrangement":{{"learned_seats":{},"spread":{},"target":{},"sims":[)",
                       a.learned_seats, a.spread, cli::json_string(a.target));
    for (size_t i = 0; i < a.sims.size(); ++i) {
      const auto& m = a.sims[i];
      out += fmt::format(
          R"({}{{"seats":{},"runs":{},"requested":{},"placed":{},"placed_pct":{},)"
          R"("overlap_pairs":{},"runs_with_overlap":{},"judged":{},"correct":{},"correct_pct":{},)"
          R"("by_object":{{)",
          i ? "," : "", m.seats, m.runs, m.requested, m.placed, num(m.placed_pct()),
          m.overlap_pairs, m.runs_with_overlap, m.judged, m.correct, num(m.correct_pct()));
      bool first = true;
      for (const auto& [n, c] : m.by_object) {
        out += fmt::format(R"({}{}:{{"correct":{},"judged":{}}})", first ? "" : ",",
                           cli::json_string(n), c.first, c.second);
        first = false;
      }
      out += "}}";
    }
    out += "]}";
  }
  fmt::print("{}}}\n", out);
}

void print_table(const learner::EvalReport& r) {
  fmt::print("key: {}/{}/{}/{}\n", r.key.kitchen, r.key.human, r.key.context, r.key.table);
  if (r.fit) {
    const auto& f = *r.fit;
    fmt::print("\n(a) held-out fit: {} ({} folds), mean log-likelihood per placement (nats)\n",
               f.method, f.folds);
    for (const auto& [s, b] : f.boxes)
      fmt::print("    uniform baseline on {}: box x [{:.3f}, {:.3f}] y [{:.3f}, {:.3f}] ({})\n", s,
                 b.xmin, b.xmax, b.ymin, b.ymax, f.box_source.at(s));
    fmt::print(
        "    columns: mean, median, % of placements above uniform (, mean k over folds);\n"
        "    sil and bic: the thesis model (SPEC 5), arr: the arrangement model (SPEC 8)\n");
    fmt::print(
        "{:<31} {:>4} {:>7} | {:>7} {:>7} {:>5} | {:>7} {:>7} {:>5} {:>4} | {:>8} {:>7} {:>5} "
        "{:>4}\n",
        "type", "n", "uniform", "arr", "median", "win%", "sil", "median", "win%", "k", "bic",
        "median", "win%", "k");
    auto row = [](const std::string& name, const learner::FitScore& s) {
      fmt::print(
          "{:<31} {:>4} {:>7.2f} | {:>7.2f} {:>7.2f} {:>5.0f} | {:>7.2f} {:>7.2f} {:>5.0f} "
          "{:>4.1f} | {:>8.2f} {:>7.2f} {:>5.0f} {:>4.1f}\n",
          name, s.scored, s.uniform, s.arrangement, s.arrangement_median, s.arrangement_wins,
          s.silhouette, s.silhouette_median, s.silhouette_wins, s.silhouette_k, s.bic, s.bic_median,
          s.bic_wins, s.bic_k);
    };
    for (const auto& [t, s] : f.types) row(t, s);
    row("overall", f.overall);
    if (f.unscored)
      fmt::print("({} held-out placements not scored: too few training rows of their type)\n",
                 f.unscored);
  }
  if (r.sim) {
    const auto& s = *r.sim;
    std::string objs;
    for (const auto& o : s.objects) objs += (objs.empty() ? "" : ", ") + o;
    fmt::print("\n(b) table setting: {} seeded runs, {} seats, objects per seat: {}\n", s.runs,
               s.seats, objs);
    fmt::print("    seats from {}:", s.seats_source);
    for (const auto& t : s.seat_list) fmt::print(" {} ({:.3f}, {:.3f})", t.name, t.x, t.y);
    fmt::print("\n");
    fmt::print("objects placed:            {} of {}\n", s.placed, s.requested);
    fmt::print("poses on the table:        {:.1f} %\n", s.on_table_pct());
    fmt::print("spoons right of own bowl:  {:.1f} % ({} of {})\n", s.spoon_pct(), s.spoons_right,
               s.spoons);
    fmt::print("overlapping pairs per run: {:.2f} (runs with any: {:.1f} %)\n",
               s.overlaps_per_run(), s.overlap_run_pct());
    for (const auto& [p, n] : s.overlaps_by_pair) fmt::print("    {}: {}\n", p, n);
  }
  if (r.arrangement) {
    const auto& a = *r.arrangement;
    fmt::print(
        "\n(c) arrangement model (examples/set_table.pl today, spread {}): {} learned seats; "
        "relative-correct against {}\n",
        a.spread, a.learned_seats, a.target);
    fmt::print("{:>5}  {:>15}  {:>8}  {:>12}  {:>16}  {}\n", "seats", "placed", "placed%",
               "overlaps/run", "relative-correct", "by object");
    for (const auto& m : a.sims) {
      std::string by;
      for (const auto& [n, c] : m.by_object)
        by += fmt::format("{}{} {}/{}", by.empty() ? "" : ", ", n, c.first, c.second);
      fmt::print("{:>5}  {:>15}  {:>7.1f}%  {:>12.2f}  {:>15.1f}%  {}\n", m.seats,
                 fmt::format("{} of {}", m.placed, m.requested), m.placed_pct(),
                 m.runs ? double(m.overlap_pairs) / m.runs : 0.0, m.correct_pct(), by);
    }
  }
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  size_t b = 0;
  while (b <= s.size()) {
    size_t e = s.find(',', b);
    if (e == std::string::npos) e = s.size();
    if (e > b) out.push_back(s.substr(b, e - b));
    b = e + 1;
  }
  return out;
}

const cli::Registrar reg{
    "evaluate", "Held-out log-likelihood and a table-setting simulation (numbers, not pictures)",
    [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_flag("--json", o->json, "Machine-readable output");
      sub.add_option("--runs", o->eval.runs, "Simulation runs (run r uses seed S + r)")
          ->check(cli::int_range(0, 1000000));
      sub.add_option("--seats", o->eval.seats, "Seats the planner sets")
          ->check(cli::int_range(1, 64));
      sub.add_option("--seed", o->eval.seed, "Seed of the runs, the K-fold split and the fits")
          ->check(cli::seed_range());
      sub.add_option("--objects", o->objects, "Objects per seat, in planning order (comma list)");
      sub.add_option("--footprints", o->footprints,
                     "CSV type,shape,length,width overriding the footprint table");
      sub.add_option("--seats-from", o->seats_from,
                     "Seat positions: generator (ground truth), model (bowl components) or auto")
          ->check(CLI::IsMember({"auto", "generator", "model"}));
      sub.add_option("--folds", o->eval.folds, "K for K-fold (placements without episodes)")
          ->check(cli::int_range(2, 1000));
      sub.add_option("--min-samples", o->eval.min_samples, "As for learn")
          ->check(cli::int_range(1, std::numeric_limits<int>::max()));
      sub.add_option("--max-components", o->eval.max_components, "As for learn")
          ->check(cli::int_range(1, cli::kMaxComponentsLimit));
      sub.add_option("--only", o->only, "Run only the held-out fit or only the simulation")
          ->check(CLI::IsMember({"fit", "sim"}));
      sub.add_option("--model", o->model,
                     "thesis: the thesis model only; arrangement or both (default): both, side "
                     "by side")
          ->check(CLI::IsMember({"thesis", "arrangement", "both"}));
      sub.add_option("--spread", o->eval.spread,
                     "The arrangement simulation samples with spread F in (0, 1] (as "
                     "costmap_sample/3's spread(F) and examples/set_table.pl's --spread; "
                     "default 0.4, set_table.pl's default)")
          ->check(cli::spread_range());
      sub.add_option("--max-seats", o->eval.max_seat_rounds,
                     "The arrangement simulation sets 1..N seats")
          ->check(CLI::Range(1, 64));
      o->key.add(sub);
      return [o](const cli::Context& ctx) {
        auto store = cli::open_store(ctx.db_path, cli::Access::Read);
        learner::EvalOptions e = o->eval;
        e.key = o->key.filter();
        e.objects = split(o->objects);
        if (e.objects.empty()) throw Error(Error::Kind::Usage, "--objects: give at least one");
        e.bowl = e.objects.front();
        if (std::find(e.objects.begin(), e.objects.end(), "spoon") == e.objects.end()) e.spoon = "";
        e.footprints = learner::load_footprints(store);  // the store's; --footprints overrides
        if (!o->footprints.empty())
          e.footprints = learner::read_footprints(o->footprints, e.footprints);
        e.arrangement = o->model != "thesis";
        const bool gen =
            o->seats_from == "generator" || (o->seats_from == "auto" && looks_generated(store));
        if (gen) e.seats_truth = generator_seats();
        e.fit = o->only != "sim";
        e.simulate = o->only != "fit";
        const auto report = learner::evaluate(store, e);
        if (o->json)
          print_json(report);
        else
          print_table(report);
        return 0;
      };
    }};

}  // namespace
