// `placekb schema`: prints the store's schema version (and migrates an old store).
#include <fmt/format.h>

#include "cli/command.h"
#include "db/store.h"

namespace {
const placekb::cli::Registrar reg{
    "schema", "Open (and migrate) the store and print its schema version", [](CLI::App&) {
      return [](const placekb::cli::Context& ctx) {
        auto store = placekb::cli::open_store(ctx.db_path, placekb::cli::Access::Write);
        fmt::print("{} schema version {}\n", ctx.db_path, store.schema_version());
        return 0;
      };
    }};
}  // namespace
