#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <map>

#include "base/error.h"
#include "base/version.h"
#include "cli/command.h"

namespace placekb::cli {

std::vector<CommandSpec>& registry() {
  static std::vector<CommandSpec> r;
  return r;
}

}  // namespace placekb::cli

int main(int argc, char** argv) {
  using namespace placekb;
  CLI::App app{"placekb: learn object placements from VR demonstrations"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("placekb ") + placekb::kVersion);
  std::string db_path;
  app.add_option("--db", db_path, "SQLite store (default: $PLACEKB_DB, else ./placekb.db)")
      ->envname("PLACEKB_DB");
  auto& specs = cli::registry();
  std::sort(specs.begin(), specs.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, cli::Runner> runners;
  for (auto& spec : specs) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.help);
    // --db is accepted after the subcommand too: `placekb stats --db x.db`.
    sub->add_option("--db", db_path, "SQLite store")->envname("PLACEKB_DB");
    runners[sub] = spec.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  cli::Context ctx;
  ctx.db_path = db_path.empty() ? "placekb.db" : db_path;
  ctx.stderr_is_tty = isatty(STDERR_FILENO) != 0;
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    try {
      return cli::run_interruptible(sub->get_name(), run, ctx);
    } catch (const Error& e) {
      fmt::print(stderr, "placekb {}: {}\n", sub->get_name(), e.what());
      return e.kind() == Error::Kind::Usage ? 2 : 1;
    } catch (const std::exception& e) {
      fmt::print(stderr, "placekb {}: internal error: {}\n", sub->get_name(), e.what());
      return 1;
    }
  }
  return 2;
}
