// `placekb generate`: synthetic VR demonstrations (EventData/RawData JSON) for tests,
// the demo and benchmarks. See generator/generator.h and docs/generator.md.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "base/error.h"
#include "cli/command.h"
#include "cli/validators.h"
#include "generator/generator.h"

namespace {
const placekb::cli::Registrar reg{
    "generate", "Write synthetic table-setting demonstrations (EventData/RawData JSON)",
    [](CLI::App& sub) {
      auto opts = std::make_shared<placekb::generator::GenOptions>();
      sub.add_option("--out", opts->out_dir, "Directory to write the episodes into")->required();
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
      return [opts, range](const placekb::cli::Context& ctx) {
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
        auto gt = placekb::generator::generate(*opts);
        fmt::print("generated {} episodes: {} files, {} pose samples in {} (seed {}{})\n",
                   gt.episodes.size(), gt.files, gt.samples, opts->out_dir, opts->seed,
                   opts->seats_random ? ", seats random" : "");
        return 0;
      };
    }};
}  // namespace
