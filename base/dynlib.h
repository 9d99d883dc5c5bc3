// Run-time loading of the two heavy optional libraries, raptor2 (OWL logs) and cairo
// (pictures).
//
// Linking them the ordinary way makes every placekb process map about 60 shared
// libraries (curl, gnutls, kerberos, X11, fontconfig, ICU, ...) before main: ~25 ms of
// loader and page-fault work for `placekb learn`, which uses neither. Loaded on first
// use instead, a process pays only for what it parses or draws. The headers still give
// every function its type: an API struct holds decltype(&fn) pointers (see
// PLACEKB_DYNLIB_API), so a signature mismatch is a compile error, not a crash.
#pragma once

#include <string>

namespace placekb {

// A shared library opened with dlopen and never closed (its functions may sit in
// static caches of the library itself). Throws placekb::Error (Internal) naming the
// library and what needs it when the library or a symbol is missing.
class DynLib {
 public:
  DynLib(const char* soname, const char* purpose);
  DynLib(const DynLib&) = delete;
  DynLib& operator=(const DynLib&) = delete;

  void* symbol(const char* name) const;

 private:
  void* handle_;
  std::string soname_, purpose_;
};

}  // namespace placekb

// Declares a struct NAME with one member per function in LIST (an X-macro taking X),
// each of the function's own pointer type, and a loader NAME& NAME##_load() that opens
// SONAME once per process (thread-safe) and resolves every member.
#define PLACEKB_DYNLIB_MEMBER(fn) decltype(&::fn) fn = nullptr;
#define PLACEKB_DYNLIB_RESOLVE(fn) api.fn = reinterpret_cast<decltype(&::fn)>(lib.symbol(#fn));
#define PLACEKB_DYNLIB_API(NAME, SONAME, PURPOSE, LIST)    \
  struct NAME {                                            \
    LIST(PLACEKB_DYNLIB_MEMBER)                            \
  };                                                       \
  inline const NAME& NAME##_load() {                       \
    static const NAME loaded = [] {                        \
      static const ::placekb::DynLib lib(SONAME, PURPOSE); \
      NAME api;                                            \
      LIST(PLACEKB_DYNLIB_RESOLVE)                         \
      return api;                                          \
    }();                                                   \
    return loaded;                                         \
  }
