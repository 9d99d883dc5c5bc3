// `placekb import-csv [--replace NAME] FILE`: imports a thesis placement CSV (SPEC §1.4)
// as one import (SPEC §11, reasoner/csv.h): under a name of its own (the file's base name,
// with a suffix when another import holds it), which it prints; identical content imports
// nothing; --replace NAME replaces the rows of import NAME and says how many it replaced.
// A bad row imports nothing, and so does a row outside its surface's stored extent
// (learner/outside.h).
#include <fmt/format.h>

#include "cli/command.h"
#include "db/store.h"
#include "learner/outside.h"
#include "reasoner/csv.h"

namespace {

using namespace placekb;

struct Options {
  std::string file, replace;
};

const cli::Registrar reg{
    "import-csv", "Import placements from a thesis CSV file (one named import per file)",
    [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("FILE", o->file, "CSV file")->required();
      sub.add_option("--replace", o->replace,
                     "Replace the rows of the import NAME (as import-csv printed it) by FILE's")
          ->type_name("NAME");
      return [o](const cli::Context& ctx) {
        auto store = cli::open_store(ctx.db_path, cli::Access::Create);
        reasoner::CsvImportOptions io;
        if (!o->replace.empty()) io.replace = o->replace;
        // SPEC §11: a row outside its surface's stored extent refuses the whole file.
        io.check = [&](const std::vector<db::PlacementRow>& rows) {
          learner::refuse_outside(store, rows, o->file);
        };
        const auto r = reasoner::import_csv_file(store, o->file, io);
        using Status = reasoner::CsvImport::Status;
        switch (r.status) {
          case Status::Unchanged:
            fmt::print("{}: the same placements as import {} ({} placements); nothing imported\n",
                       o->file, r.name, r.rows);
            break;
          case Status::Replaced:
            fmt::print("replaced import {}: its {} placements by {} placements from {}\n", r.name,
                       r.replaced_rows, r.rows, o->file);
            break;
          case Status::Added:
            if (r.name.empty()) {
              fmt::print("{} holds no placements; nothing imported\n", o->file);
            } else {
              fmt::print("imported {} placements from {} as import {}", r.rows, o->file, r.name);
              if (!r.name_taken_by.empty())
                fmt::print(
                    " (import {} holds other placements; to replace it: placekb "
                    "import-csv --replace {} FILE)",
                    r.name_taken_by, r.name_taken_by);
              fmt::print("\n");
            }
            break;
        }
        return 0;
      };
    }};

}  // namespace
