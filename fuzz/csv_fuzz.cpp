// libFuzzer target: the thesis placement CSV (reasoner/csv.h): the record splitter
// (base/csv.h) on the bytes, then the full import (header and row checks, the all-or-nothing
// transaction) into an in-memory store from a memfd.
#include <cstdint>

#include "base/csv.h"
#include "base/error.h"
#include "db/store.h"
#include "fuzz/fuzz_support.h"
#include "reasoner/csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    auto recs = placekb::parse_csv(placekb::fuzz::as_view(data, size), "fuzz.csv");
    size_t last = 0;
    for (const auto& r : recs) {
      if (r.line < last) __builtin_trap();  // records start on increasing lines
      last = r.line;
    }
  } catch (const placekb::Error&) {
  }
  static placekb::db::Store store = placekb::db::Store::open(":memory:");
  placekb::fuzz::MemFile file(data, size);
  try {
    placekb::reasoner::import_csv(store, file.path());
  } catch (const placekb::Error&) {
  }
  return 0;
}
