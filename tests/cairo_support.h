// For the tests that draw pictures (they link cairo): cairo keeps its font faces, and
// fontconfig its configuration, in static caches; one object per test program releases
// them at exit so that LeakSanitizer (make test-asan) sees no leaks. FcFini is looked up
// at run time: fontconfig comes in through cairo and is not linked directly.
#pragma once

#include <cairo.h>
#include <dlfcn.h>

namespace placekb::test {

struct ReleaseCairoCaches {
  ~ReleaseCairoCaches() {
    cairo_debug_reset_static_data();
    if (auto* fini = reinterpret_cast<void (*)()>(dlsym(RTLD_DEFAULT, "FcFini"))) fini();
  }
};
// Inline: one object for the program, whichever test files include this.
inline ReleaseCairoCaches release_cairo_caches;

}  // namespace placekb::test
