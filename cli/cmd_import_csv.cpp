// `placekb import-csv FILE`: imports a thesis placement CSV (SPEC §1.4). Re-importing a
// file of the same base name replaces its rows; a bad row imports nothing.
#include <fmt/format.h>

#include "cli/command.h"
#include "db/store.h"
#include "reasoner/csv.h"

namespace {
const placekb::cli::Registrar reg{
    "import-csv", "Import placements from a thesis CSV file", [](CLI::App& sub) {
      auto file = std::make_shared<std::string>();
      sub.add_option("FILE", *file, "CSV file")->required();
      return [file](const placekb::cli::Context& ctx) {
        auto store = placekb::cli::open_store(ctx.db_path, placekb::cli::Access::Create);
        size_t n = placekb::reasoner::import_csv(store, *file);
        fmt::print("imported {} placements from {}\n", n, *file);
        return 0;
      };
    }};
}  // namespace
