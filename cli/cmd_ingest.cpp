// `placekb ingest PATH... [--kitchen K --human H --context C --table T] [--replace]
//  [--keep-going] [--jobs N]`: RobCoG episodes into the store (SPEC §1, §2).
//
// stdout: one line per episode (added / replaced / unchanged / failed) and per skipped
// file, each printed (and flushed) as it happens. stderr: progress (a line rewritten in
// place on a terminal, a plain line every 5 s otherwise), the errors, and "no RobCoG logs
// found in PATH" for a path that held none. Exit 1 when an episode failed (with
// --keep-going the good ones are in the store; without it the store is left as it was) or
// when no path held a RobCoG log; 130/143 when SIGINT/SIGTERM stopped it (cli/interrupt.h).
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>

#include "base/interrupt.h"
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
        auto store = placekb::cli::open_store(ctx.db_path, placekb::cli::Access::Create);
        placekb::ingest::Options opts = args->opts;
        opts.progress = ctx.stderr_is_tty ? placekb::ingest::Options::Progress::Terminal
                                          : placekb::ingest::Options::Progress::Lines;
        if (const char* sec = std::getenv("PLACEKB_PROGRESS_SECONDS"))  // docs/ingest.md
          opts.progress_seconds = std::strtod(sec, nullptr);
        // Placements are derived from episodes: extract each one's inside its own
        // transaction, so `placements` and `learn` see them and a kill loses neither.
        opts.before_commit = [](const placekb::db::Store& s, int64_t id) {
          placekb::reasoner::extract_placements(s, id);
        };
        // Each line as it happens, flushed, so that a piped log follows the run.
        opts.on_skipped = [](const std::string& s) {
          fmt::print("skipped {}\n", s);
          std::fflush(stdout);
        };
        opts.on_episode = [](const EpisodeResult& e) {
          switch (e.status) {
            case EpisodeResult::Status::Added:
            case EpisodeResult::Status::Replaced:
              fmt::print("{} {}: {} entities, {} events, {} pose samples\n",
                         e.status == EpisodeResult::Status::Added ? "added" : "replaced", e.name,
                         e.entities, e.events, e.samples);
              break;
            case EpisodeResult::Status::Unchanged:
              fmt::print("unchanged {}\n", e.name);
              break;
            case EpisodeResult::Status::Failed:
              fmt::print("failed {}\n", e.name);
              std::fflush(stdout);
              fmt::print(stderr, "placekb ingest: {}\n", e.error);
              break;
          }
          std::fflush(stdout);
        };
        auto report = placekb::ingest::ingest_paths(store, args->paths, opts);
        for (const auto& m : report.paired) fmt::print("paired {}\n", m);
        for (const auto& o : report.ontologies) {
          fmt::print("ontology {}: {} classes{}\n", o.name, o.classes,
                     o.status == placekb::db::OntologyStatus::Unchanged  ? " (unchanged)"
                     : o.status == placekb::db::OntologyStatus::Replaced ? " (replaced)"
                                                                         : "");
        }
        int failed = 0;
        for (const auto& e : report.episodes) failed += e.status == EpisodeResult::Status::Failed;
        for (const auto& m : report.no_logs) fmt::print(stderr, "placekb ingest: {}\n", m);
        // Episodes that an older placekb ingested without placements get them now.
        try {
          placekb::reasoner::refresh_placements(store);
        } catch (const placekb::Error& e) {
          if (placekb::interrupted()) throw;  // said as an interruption (cli/interrupt.h)
          fmt::print(stderr, "placekb ingest: placement extraction failed: {}\n", e.what());
          return 1;
        }
        if (failed > 0) {
          fmt::print(stderr, "placekb ingest: {} episode(s) failed, {} landed\n", failed,
                     report.episodes.size() - failed);
          return 1;
        }
        // Nothing to ingest (no log, no ontology): say so in the exit code.
        return report.episodes.empty() && report.ontologies.empty() ? 1 : 0;
      };
    }};

}  // namespace
