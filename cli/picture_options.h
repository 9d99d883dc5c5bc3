// `--png FILE`, `--svg FILE` and `--replace` of the commands that draw (costmap, seats), and
// the output-file check they share (base/output_file.h, SPEC §11): never the store, an
// existing file only when placekb drew it (or with --replace), each replacement reported
// on stderr.
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "base/output_file.h"
#include "cli/command.h"

namespace placekb::cli {

struct PictureOptions {
  std::string png, svg;
  bool replace = false;

  // what: "the costmap", "the seat layout of the key".
  void add(CLI::App& sub, const std::string& what) {
    sub.add_option("--png", png, fmt::format("Draw {} to this PNG file", what));
    sub.add_option("--svg", svg, fmt::format("Draw {} to this SVG file", what));
    sub.add_flag("--replace", replace,
                 "Overwrite a --png/--svg file that placekb did not draw (one it drew is "
                 "overwritten anyway; the store never is)");
  }
  bool any() const { return !png.empty() || !svg.empty(); }

  // Before anything is computed: Error(Conflict) or Error(Usage) when a file must not be
  // written; else the report lines for print_report after drawing.
  std::vector<std::string> check(const Context& ctx) const {
    std::vector<output::PictureTarget> targets;
    if (!png.empty()) targets.push_back({"--png", png});
    if (!svg.empty()) targets.push_back({"--svg", svg});
    return output::check_pictures(targets, ctx.db_path, replace);
  }

  static void print_report(const std::string& command, const std::vector<std::string>& lines) {
    for (const auto& l : lines) fmt::print(stderr, "placekb {}: {}\n", command, l);
  }
};

}  // namespace placekb::cli
