// `placekb query 'GOAL'`: runs a Prolog goal with library(placekb) loaded and the store
// opened, printing each solution's bindings (`Var = Value` per line, solutions separated
// by a blank line), or `false` with exit status 1.
//
// It runs swipl rather than embedding libswipl, so the CLI binary does not depend on the
// Prolog runtime's initialisation and signal handling. The driver is
// placekb:'$placekb_cli_main' in prolog/placekb.pl. Paths, overridable by environment:
//   PLACEKB_SWIPL       the swipl executable (default: the one CMake found)
//   PLACEKB_SOURCE_DIR  the source tree; library(placekb) is in its prolog/ folder
//   PLACEKB_BUILD_DIR   the build tree; placekb4pl.so is in its lib/ folder
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "base/error.h"
#include "cli/command.h"
#include "cli/validators.h"

namespace {

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return (v && *v) ? std::string(v) : std::string(fallback);
}

struct QueryArgs {
  std::string goal;
  int limit = 0;
};

const placekb::cli::Registrar reg{
    "query", "Run a Prolog goal with library(placekb) loaded and print each solution's bindings",
    [](CLI::App& sub) {
      auto args = std::make_shared<QueryArgs>();
      sub.add_option("GOAL", args->goal, "Prolog goal, e.g. 'u_occurs(E, Ev, S, T)'")->required();
      sub.add_option("--limit", args->limit, "Print at most N solutions (0: all)")
          ->check(placekb::cli::int_range(0, std::numeric_limits<int>::max()));
      return [args](const placekb::cli::Context& ctx) -> int {
        const std::string swipl = env_or("PLACEKB_SWIPL", PLACEKB_SWIPL);
        const std::string src = env_or("PLACEKB_SOURCE_DIR", PLACEKB_SOURCE_DIR);
        const std::string build = env_or("PLACEKB_BUILD_DIR", PLACEKB_BUILD_DIR);
        std::vector<std::string> argv = {swipl,
                                         "-q",
                                         "--no-packs",
                                         "-p",
                                         "library=" + src + "/prolog",
                                         "-p",
                                         "foreign=" + build + "/lib",
                                         "-g",
                                         "use_module(library(placekb))",
                                         "-g",
                                         "placekb:'$placekb_cli_main'",
                                         "-t",
                                         "halt(1)",
                                         "--",
                                         ctx.db_path,
                                         args->goal,
                                         std::to_string(args->limit)};
        std::vector<char*> cargv;
        for (auto& a : argv) cargv.push_back(a.data());
        cargv.push_back(nullptr);
        std::fflush(stdout);
        std::fflush(stderr);
        execvp(cargv[0], cargv.data());
        throw placekb::Error(placekb::Error::Kind::Internal,
                             fmt::format("cannot run '{}': {}", swipl, std::strerror(errno)));
      };
    }};

}  // namespace
