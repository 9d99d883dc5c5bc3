// Helpers shared by the Catch2 tests.
#pragma once

#include <fmt/format.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

namespace placekb::test {

// ../shared/data, from $PLACEKB_SHARED_DATA or the path CMake computed.
inline std::filesystem::path shared_data() {
  if (const char* env = std::getenv("PLACEKB_SHARED_DATA")) return env;
  return PLACEKB_SHARED_DATA;
}

// The shared file at rel, or nullopt after printing a visible SKIPPED line.
inline std::optional<std::filesystem::path> shared_file(const std::string& rel) {
  auto p = shared_data() / rel;
  if (std::filesystem::exists(p)) return p;
  fmt::print(stderr, "SKIPPED: {} is absent (tests that need ../shared/data do not run)\n",
             p.string());
  WARN("SKIPPED: " << p.string() << " is absent");
  return std::nullopt;
}

// A fresh temporary directory, removed when the object dies.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ = std::filesystem::temp_directory_path() /
            fmt::format("placekb_{}_{}_{}", tag, getpid(), counter()++);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::filesystem::path path_;
};

}  // namespace placekb::test
