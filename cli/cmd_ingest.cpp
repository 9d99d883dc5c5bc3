// `placekb ingest PATH... [--kitchen K --human H --context C --table T] [--replace]
//  [--keep-going] [--jobs N]`: RobCoG episodes into the store (SPEC §1, §2).
//
// stdout: one line per episode (added / replaced / unchanged / failed) and per skipped
// file. stderr: progress when it is a terminal, and the error. Exit 1 when an episode
// failed (with --keep-going the good ones are in the store; without it the store is left
// as it was).
#include <fmt/format.h>

#include "cli/command.h"
#include "db/store.h"
#include "ingest/ingest.h"
#include "reasoner/placements.h"

namespace {

using placekb::ingest::EpisodeResult;

struct Args {
  std::vector<std::string> paths;
  placekb::ingest::Options opts;
};

const placekb::cli::Registrar reg{
    "ingest", "Ingest RobCoG episodes (event logs JSON/OWL, RawData pose streams)",
    [](CLI::App& sub) {
      auto args = std::make_shared<Args>();
      sub.add_option("paths", args->paths, "Files or directories (walked recursively)")->required();
      sub.add_option("--kitchen", args->opts.kitchen, "Kitchen, when the log names none")
          ->capture_default_str();
      sub.add_option("--human", args->opts.human, "Human, when the log names none")
          ->capture_default_str();
      sub.add_option("--context", args->opts.context, "Context, when the log names none")
          ->capture_default_str();
      sub.add_option("--table", args->opts.table, "Table, when the log names none")
          ->capture_default_str();
      sub.add_flag("--replace", args->opts.replace,
                   "Replace an episode whose name exists with different content");
      sub.add_flag("--keep-going", args->opts.keep_going,
                   "Report and skip bad episodes; the good ones land");
      sub.add_option("--jobs,-j", args->opts.jobs, "Parser threads (one writer)")
          ->capture_default_str()
          ->check(CLI::Range(1, 256));
      return [args](const placekb::cli::Context& ctx) {
        auto store = placekb::db::Store::open(ctx.db_path);
        placekb::ingest::Options opts = args->opts;
        opts.progress = ctx.stderr_is_tty;
        // Placements are derived from episodes: extract each one's inside its own
        // transaction, so `placements` and `learn` see them and a kill loses neither.
        opts.before_commit = [](const placekb::db::Store& s, int64_t id) {
          placekb::reasoner::extract_placements(s, id);
        };
        auto report = placekb::ingest::ingest_paths(store, args->paths, opts);
        for (const auto& s : report.skipped) fmt::print("skipped {}\n", s);
        for (const auto& o : report.ontologies) {
          fmt::print("ontology {}: {} classes{}\n", o.name, o.classes,
                     o.status == placekb::db::OntologyStatus::Unchanged  ? " (unchanged)"
                     : o.status == placekb::db::OntologyStatus::Replaced ? " (replaced)"
                                                                         : "");
        }
        int failed = 0;
        uint64_t samples = 0;
        for (const auto& e : report.episodes) {
          switch (e.status) {
            case EpisodeResult::Status::Added:
            case EpisodeResult::Status::Replaced:
              fmt::print("{} {}: {} entities, {} events, {} pose samples\n",
                         e.status == EpisodeResult::Status::Added ? "added" : "replaced", e.name,
                         e.entities, e.events, e.samples);
              samples += e.samples;
              break;
            case EpisodeResult::Status::Unchanged:
              fmt::print("unchanged {}\n", e.name);
              break;
            case EpisodeResult::Status::Failed:
              ++failed;
              fmt::print("failed {}\n", e.name);
              fmt::print(stderr, "placekb ingest: {}\n", e.error);
              break;
          }
        }
        // Episodes that an older placekb ingested without placements get them now.
        try {
          placekb::reasoner::refresh_placements(store);
        } catch (const placekb::Error& e) {
          fmt::print(stderr, "placekb ingest: placement extraction failed: {}\n", e.what());
          return 1;
        }
        if (failed > 0) {
          fmt::print(stderr, "placekb ingest: {} episode(s) failed, {} landed\n", failed,
                     report.episodes.size() - failed);
          return 1;
        }
        return 0;
      };
    }};

}  // namespace
