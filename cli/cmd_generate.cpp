// `placekb generate`: synthetic VR demonstrations (EventData/RawData JSON) for tests,
// the demo and benchmarks. See generator/generator.h and docs/generator.md.
//
// Data safety (SPEC §11, base/output_file.h): --out is a directory generate made (missing
// or empty before, then marked by DIR/.placekb-generate, which lists the files it wrote);
// one that holds anything else is refused unless --replace. A rerun deletes only the files
// the marker lists, and says so on stderr, as it says which files of others it replaced.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/output_file.h"
#include "cli/command.h"
#include "cli/validators.h"
#include "generator/generator.h"

namespace {

// The marker of a directory generate made (base/output_file.h).
constexpr const char* kMarker = ".placekb-generate";

const placekb::cli::Registrar reg{
    "generate", "Write synthetic table-setting demonstrations (EventData/RawData JSON)",
    [](CLI::App& sub) {
      auto opts = std::make_shared<placekb::generator::GenOptions>();
      sub.add_option("--out", opts->out_dir,
                     "Directory to write the episodes into: new, empty, or made by an earlier "
                     "generate (whose files are replaced)")
          ->required();
      auto replace = std::make_shared<bool>(false);
      sub.add_flag("--replace", *replace,
                   "Write into an --out directory generate did not make (files of the same "
                   "names are replaced, nothing else is deleted)");
      sub.add_option("--episodes", opts->episodes,
                     "Number of episodes (families in the thesis's proportions 5:11:9:11)")
          ->check(placekb::cli::int_range(1, 1000000));
      sub.add_option("--seed", opts->seed, "Random seed; the same seed gives the same files")
          ->check(placekb::cli::seed_range());
      sub.add_flag("--seats-random", opts->seats_random,
                   "Destinations uniformly random on the table (no structure to learn)");
      sub.add_option("--table-seats", opts->table_seats,
                     "Seats of the table layout (1..6; default 4, the thesis kitchen's)")
          ->check(CLI::Range(1, 6));
      auto range = std::make_shared<std::string>();
      sub.add_option("--seats-per-episode", *range,
                     "MIN-MAX seats a full-breakfast episode sets (default 2-4)");
      sub.add_option("--seat-jitter", opts->seat_jitter,
                     "Standard deviation (m) of each seat's position per episode")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--facing-jitter", opts->facing_jitter_deg,
                     "Standard deviation (degrees) of each seat's facing per episode")
          ->check(CLI::NonNegativeNumber);
      return [opts, range, replace](const placekb::cli::Context& ctx) {
        if (!range->empty()) {
          int lo = 0, hi = 0;
          char dash = 0;
          if (std::sscanf(range->c_str(), "%d%c%d", &lo, &dash, &hi) == 3 && dash == '-' &&
              lo >= 1 && hi >= lo) {
            opts->min_seats_per_episode = lo;
            opts->max_seats_per_episode = hi;
          } else if (std::sscanf(range->c_str(), "%d", &lo) == 1 && lo >= 1) {
            opts->min_seats_per_episode = opts->max_seats_per_episode = lo;
          } else {
            throw placekb::Error(placekb::Error::Kind::Usage,
                                 "--seats-per-episode: expected MIN-MAX, e.g. 2-3");
          }
        }
        if (ctx.stderr_is_tty && opts->episodes >= 100)
          opts->progress = [](int done, int total) {
            if (done % std::max(1, total / 100) == 0 || done == total)
              fmt::print(stderr, "\r{}/{} episodes{}", done, total, done == total ? "\n" : "");
          };
        namespace output = placekb::output;
        const output::MarkedDir dir{opts->out_dir, kMarker, "generate", "--out"};
        for (const auto& line : output::prepare_dir(dir, *replace))
          fmt::print(stderr, "placekb generate: {}\n", line);
        std::vector<std::string> files;
        for (const auto& name : placekb::generator::episode_names(opts->episodes))
          for (const char* kind : {"EventData_", "RawData_"})
            files.push_back(fmt::format("{}{}.json", kind, name));
        if (const auto note = output::note_existing(dir, files); !note.empty())
          fmt::print(stderr, "placekb generate: {}\n", note);
        output::write_marker(dir, files);  // first: an interrupted run is cleaned up next time
        auto gt = placekb::generator::generate(*opts);
        fmt::print("generated {} episodes: {} files, {} pose samples in {} (seed {}{})\n",
                   gt.episodes.size(), gt.files, gt.samples, opts->out_dir, opts->seed,
                   opts->seats_random ? ", seats random" : "");
        return 0;
      };
    },
    "it writes log files into --out DIR; bring them into a store with `placekb --db FILE "
    "ingest DIR`"};
}  // namespace
