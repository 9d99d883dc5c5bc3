// The JSON event log, "format": "robcog-events/1" (SPEC §1.1), parsed with simdjson's
// On Demand API so every error can name the byte offset of the offending value.
#pragma once

#include <string>
#include <string_view>

#include "ingest/episode.h"

namespace placekb::ingest {

struct JsonLogResult {
  bool is_event_log = true;  // false: a lone *.json that is not robcog-events/1
  std::string not_a_log_reason;
  Episode episode;
};

// Parses bytes (the whole file) read from path. For a named log (EventData_<id>.json)
// every problem throws Error(InvalidInput) "path: byte N: expected ..."; for a lone JSON
// (lone == true) a file that is not a robcog-events/1 object is reported as such, not
// thrown, because it is not ours.
JsonLogResult parse_event_json(const std::string& path, std::string_view bytes,
                               const std::string& id, bool lone);

}  // namespace placekb::ingest
