// libFuzzer target: the JSON event log parser (ingest/event_json.h), both as a named
// log (every problem throws) and as a lone JSON (a foreign file is reported, not thrown).
#include <cstdint>

#include "base/error.h"
#include "fuzz/fuzz_support.h"
#include "ingest/event_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto bytes = placekb::fuzz::as_view(data, size);
  for (bool lone : {false, true}) {
    try {
      auto r = placekb::ingest::parse_event_json("fuzz.json", bytes, "fuzz", lone);
      // Touch the result so a dangling view inside it would be reported.
      size_t n = r.episode.name.size() + r.not_a_log_reason.size();
      for (const auto& e : r.episode.entities) n += e.name.size() + e.cls.size();
      for (const auto& e : r.episode.events) n += e.participants.size() + e.type.size();
      if (n == static_cast<size_t>(-1)) return 1;
    } catch (const placekb::Error&) {
    }
  }
  return 0;
}
