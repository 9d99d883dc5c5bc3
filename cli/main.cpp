#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <vector>

#include "base/error.h"
#include "base/version.h"
#include "cli/command.h"
#include "db/store_file.h"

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
  // --db beats $PLACEKB_DB wherever it is given, before or after the subcommand (SPEC
  // §11). So the environment is read here, after parsing, not through CLI11's envname():
  // an envname on the subcommand's --db would overwrite the main --db given before it.
  std::string db_main, db_sub;
  CLI::Option* db_main_opt =
      app.add_option("--db", db_main, "SQLite store (default: $PLACEKB_DB, else ./placekb.db)");
  std::vector<CLI::Option*> db_sub_opts;
  std::map<CLI::App*, std::pair<CLI::Option*, std::string>> no_store;  // sub -> its --db, why
  auto& specs = cli::registry();
  std::sort(specs.begin(), specs.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, cli::Runner> runners;
  for (auto& spec : specs) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.help);
    // --db is accepted after the subcommand too: `placekb stats --db x.db`.
    db_sub_opts.push_back(
        sub->add_option("--db", db_sub,
                        spec.no_store.empty()
                            ? "SQLite store (default: $PLACEKB_DB, else ./placekb.db)"
                            : "Refused: " + spec.name + " uses no store (" + spec.no_store + ")"));
    if (!spec.no_store.empty()) no_store[sub] = {db_sub_opts.back(), spec.no_store};
    runners[sub] = spec.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  // A command that uses no store refuses --db, before or after it, rather than ignore it
  // ($PLACEKB_DB, set for other commands, is not an error).
  for (const auto& [sub, why] : no_store) {
    if (!sub->parsed() || (db_main_opt->count() == 0 && why.first->count() == 0)) continue;
    fmt::print(stderr, "placekb {}: --db: {} uses no store, so --db would be ignored; {}\n",
               sub->get_name(), sub->get_name(), why.second);
    return 2;
  }
  cli::Context ctx;
  bool sub_given = false;
  for (const CLI::Option* o : db_sub_opts) sub_given = sub_given || o->count() > 0;
  if (db_main_opt->count() > 0 && sub_given && db_main != db_sub) {
    fmt::print(stderr, "placekb: --db given twice ({} and {}); give it once\n", db_main, db_sub);
    return 2;
  }
  const char* env = std::getenv("PLACEKB_DB");
  if (sub_given)
    ctx.db_path = db_sub;
  else if (db_main_opt->count() > 0)
    ctx.db_path = db_main;
  else if (env && *env)
    ctx.db_path = env;
  else
    ctx.db_path = "placekb.db";
  if (ctx.db_path.empty()) {
    fmt::print(stderr, "placekb: --db needs a file name\n");
    return 2;
  }
  ctx.stderr_is_tty = isatty(STDERR_FILENO) != 0;
  // A first write that fails leaves no empty store behind (SPEC section 11); one that
  // another process has open, or that holds anything, stays (db/store_file.h).
  struct stat before {};
  const bool existed = ::stat(ctx.db_path.c_str(), &before) == 0;
  auto discard = [&](int rc) {
    if (rc != 0 && !existed) db::discard_if_empty(ctx.db_path);
    return rc;
  };
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    try {
      return discard(cli::run_interruptible(sub->get_name(), run, ctx));
    } catch (const Error& e) {
      fmt::print(stderr, "placekb {}: {}\n", sub->get_name(), e.what());
      return discard(e.kind() == Error::Kind::Usage ? 2 : 1);
    } catch (const std::exception& e) {
      fmt::print(stderr, "placekb {}: internal error: {}\n", sub->get_name(), e.what());
      return discard(1);
    }
  }
  return 2;
}
