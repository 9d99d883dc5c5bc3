// Subcommand registry for the placekb CLI.
//
// Each cli/cmd_<name>.cpp defines one subcommand and registers it with a file-scope
//   static const placekb::cli::Registrar reg{"name", "help", setup_fn};
// setup_fn adds its options to the CLI11 subcommand and returns the function that
// runs it. main.cpp parses, resolves the database path, and maps errors to exit codes:
// 0 success, 1 bad input or failed query (placekb::Error), 2 usage (CLI11 or Error::Usage).
// Commands open the store through open_store() below, never db::Store::open directly.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "cli/interrupt.h"
#include "db/store.h"

namespace placekb::cli {

struct Context {
  std::string db_path;  // --db, else $PLACEKB_DB, else ./placekb.db
  bool stderr_is_tty = false;
};

using Runner = std::function<int(const Context&)>;
using Setup = std::function<Runner(CLI::App& sub)>;

struct CommandSpec {
  std::string name;
  std::string help;
  Setup setup;
  // Empty for a command that opens the store; else it uses none, main.cpp refuses --db for
  // it (a usage error, not an option accepted and ignored), and this says what it does
  // instead: "it makes its own store, DIR/demo.db, in the directory --dir names".
  std::string no_store;
};

std::vector<CommandSpec>& registry();

// How a command opens the store (SPEC section 11):
//   Read    read-only: writes nothing, and works on a store this process may not write;
//   Write   read-write, migrating an older schema;
//   Create  read-write, creating the file when it is missing: only the commands that bring
//           data in (ingest, import-csv, surface set, alias add).
// Read and Write refuse a missing file (Error NotFound, naming it), so a mistyped path
// never becomes a new empty store. A Write or Create on a store this process may not write
// fails at once (Error Permission, naming the file). cli/open_store.cpp.
enum class Access { Read, Write, Create };
db::Store open_store(const std::string& path, Access access);

struct Registrar {
  Registrar(std::string name, std::string help, Setup setup, std::string no_store = "") {
    registry().push_back({std::move(name), std::move(help), std::move(setup), std::move(no_store)});
  }
};

}  // namespace placekb::cli
