// libFuzzer target: the OWL (RDF/XML) event log parser (ingest/event_owl.h).
#include <cstdint>

#include "base/error.h"
#include "fuzz/fuzz_support.h"
#include "ingest/event_owl.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    auto ep =
        placekb::ingest::parse_event_owl("fuzz.owl", placekb::fuzz::as_view(data, size), "fuzz");
    size_t n = ep.name.size();
    for (const auto& e : ep.entities) n += e.name.size() + e.kind.size();
    for (const auto& e : ep.events) n += e.participants.size() + e.type.size();
    if (n == static_cast<size_t>(-1)) return 1;
  } catch (const placekb::Error&) {
  }
  return 0;
}
