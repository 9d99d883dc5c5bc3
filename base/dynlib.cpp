#include "base/dynlib.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include "base/error.h"

namespace placekb {

DynLib::DynLib(const char* soname, const char* purpose)
    : handle_(dlopen(soname, RTLD_NOW | RTLD_LOCAL)), soname_(soname), purpose_(purpose) {
  if (!handle_) {
    const char* why = dlerror();
    throw Error(Error::Kind::Internal,
                fmt::format("{} needs {}, which cannot be loaded: {} (install it with "
                            "scripts/install-deps.sh)",
                            purpose_, soname_, why ? why : "unknown error"));
  }
}

void* DynLib::symbol(const char* name) const {
  dlerror();
  void* p = dlsym(handle_, name);
  if (!p)
    throw Error(Error::Kind::Internal,
                fmt::format("{}: {} has no symbol {} (version too old?)", purpose_, soname_, name));
  return p;
}

}  // namespace placekb
