// Subcommand registry for the placekb CLI.
//
// Each cli/cmd_<name>.cpp defines one subcommand and registers it with a file-scope
//   static const placekb::cli::Registrar reg{"name", "help", setup_fn};
// setup_fn adds its options to the CLI11 subcommand and returns the function that
// runs it. main.cpp parses, resolves the database path, and maps errors to exit codes:
// 0 success, 1 bad input or failed query (placekb::Error), 2 usage (CLI11 or Error::Usage).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "cli/interrupt.h"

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
};

std::vector<CommandSpec>& registry();

struct Registrar {
  Registrar(std::string name, std::string help, Setup setup) {
    registry().push_back({std::move(name), std::move(help), std::move(setup)});
  }
};

}  // namespace placekb::cli
