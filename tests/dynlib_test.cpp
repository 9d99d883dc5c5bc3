// base/dynlib: the optional libraries are loaded on first use, and a missing one is a clear
// error. The placekb binary itself must not link them (that is the point: see dynlib.h).
#include <fmt/format.h>
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "base/dynlib.h"
#include "base/error.h"

using placekb::DynLib;
using placekb::Error;

TEST_CASE("a missing library names itself and what needs it") {
  try {
    DynLib lib("libplacekb-no-such-library.so.7", "drawing test pictures");
    FAIL("dlopen of a missing library succeeded");
  } catch (const Error& e) {
    std::string msg = e.what();
    CHECK(e.kind() == Error::Kind::Internal);
    CHECK(msg.find("drawing test pictures needs libplacekb-no-such-library.so.7") !=
          std::string::npos);
    CHECK(msg.find("install-deps.sh") != std::string::npos);
  }
}

TEST_CASE("a missing symbol names the library and the symbol") {
  DynLib libm("libm.so.6", "testing");
  CHECK(libm.symbol("cos") != nullptr);
  try {
    libm.symbol("placekb_no_such_symbol");
    FAIL("dlsym of a missing symbol succeeded");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "testing: libm.so.6 has no symbol placekb_no_such_symbol (version too old?)");
  }
}

TEST_CASE("the placekb binary does not link raptor2 or cairo") {
  const std::filesystem::path exe = std::filesystem::path(PLACEKB_BUILD_DIR) / "placekb";
  if (!std::filesystem::exists(exe)) {
    WARN("SKIPPED: placekb is not built");
    return;
  }
  // ldd lists every library the loader maps at start-up, transitive ones included.
  std::string out;
  FILE* p = popen(fmt::format("ldd '{}'", exe.string()).c_str(), "r");
  REQUIRE(p);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  REQUIRE(pclose(p) == 0);
  INFO(out);
  CHECK(out.find("libsqlite3") != std::string::npos);  // ldd did list the real libraries
  CHECK(out.find("libraptor2") == std::string::npos);
  CHECK(out.find("libcairo") == std::string::npos);
  CHECK(out.find("libcurl") == std::string::npos);
}
