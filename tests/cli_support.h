// Running the placekb program as a user does, for the CLI tests (cli_safety_test,
// output_files_test): a shell command line in a temporary directory, its exit code,
// stdout and stderr. PLACEKB_CLI overrides the program (default: BUILD/placekb), to run
// the tests against another build.
#pragma once

#include <fmt/format.h>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/test_support.h"

namespace placekb::test {

inline std::string exe() {
  const char* e = std::getenv("PLACEKB_CLI");
  return e && *e ? e : std::string(PLACEKB_BUILD_DIR) + "/placekb";
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

struct Run {
  int rc = -1;
  std::string out, err;
  std::string all() const { return out + err; }
};

// Runs `env placekb args` (args and env already shell-quoted) in dir.
inline Run cli(const TempDir& dir, const std::string& args, const std::string& env = "") {
  const std::string out = dir.file("stdout.txt"), err = dir.file("stderr.txt");
  const std::string cmd = fmt::format("cd '{}' && env -u PLACEKB_DB {} '{}' {} >'{}' 2>'{}'",
                                      dir.path().string(), env, exe(), args, out, err);
  const int st = std::system(cmd.c_str());
  Run r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  UNSCOPED_INFO("$ placekb " << args << "\n" << r.out << r.err << "(exit " << r.rc << ")");
  return r;
}

}  // namespace placekb::test
