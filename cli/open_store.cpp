// open_store(): how every command opens the store (cli/command.h).
#include <fmt/format.h>
#include <sys/stat.h>

#include "base/error.h"
#include "cli/command.h"

namespace placekb::cli {

db::Store open_store(const std::string& path, Access access) {
  db::OpenOptions o;
  o.read_only = access == Access::Read;
  o.create = access == Access::Create;
  try {
    return db::Store::open(path, o);
  } catch (const Error& e) {
    struct stat st {};
    if (access == Access::Create || e.kind() != Error::Kind::NotFound ||
        ::stat(path.c_str(), &st) == 0) {
      throw;
    }
    // A missing store: say which commands make one (a mistyped --db lands here).
    throw Error(e.kind(),
                fmt::format("{} (ingest, import-csv, surface set, footprint set|import and "
                            "alias add create a store; check --db and $PLACEKB_DB)",
                            e.what()));
  }
}

}  // namespace placekb::cli
