// `placekb generate`: synthetic VR demonstrations (EventData/RawData JSON) for tests,
// the demo and benchmarks. See generator/generator.h and docs/generator.md.
#include <fmt/format.h>

#include <algorithm>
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
      return [opts](const placekb::cli::Context& ctx) {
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
