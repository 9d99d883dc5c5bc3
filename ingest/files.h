// Finding RobCoG files and grouping them into episodes (SPEC §1).
//
// Naming forms: EventData_<id>.{json,owl} with RawData_<id>.json, the 2016 form
// <id>_EventData.{owl,json} with <id>_RawData.json, and USemLog's <id>_ED.owl (SPEC §12;
// its world state pairs in a later slice). Any other *.json is a candidate
// "lone" event log whose content decides (it must say "format": "robcog-events/1"); its
// id is the file's stem. Files pair by (directory, id): a RawData pairs with the event
// log of the same id in the same directory.
//
// A RawData without an event log is skipped with a report line: the episode's name,
// entities and time span come from the event log, so poses alone do not make one.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace placekb::ingest {

// LoneOwl: any other *.owl, an ontology (SPEC §9) or an event log by its content.
enum class LogFormat { Json, Owl, LoneJson, LoneOwl };

struct Candidate {
  std::string id;
  std::string event_path;
  LogFormat format = LogFormat::Json;
  std::string raw_path;  // empty when there is none
  size_t arg = 0;        // the index of the path argument the event log was found under
  // The path argument that named the pose stream, when it was named on its own.
  std::optional<size_t> raw_arg;
};

// What one path argument held, for "no RobCoG logs found in PATH".
struct ArgFiles {
  bool directory = false;
  size_t files = 0;  // regular files (the argument itself, for a file)
  size_t csv = 0;    // of them *.csv: placement tables, which `placekb import-csv` reads
};

struct Discovery {
  std::vector<Candidate> candidates;  // sorted by (directory, id): a stable write order
  std::vector<std::string> skipped;   // "path: reason", once per file
  std::vector<ArgFiles> args;         // one per path argument, in order
  // "EVENT with RAW (beside it)": an event log named on its own takes the pose stream of
  // its id from its directory, as a directory ingest would pair them.
  std::vector<std::string> paired;
};

// Walks files and directories (recursively, following no symlinked directories twice).
// Throws Error(InvalidInput) for a path that does not exist, and Error(Conflict) when two
// event logs (or two RawData files) claim the same id in one directory.
Discovery discover(const std::vector<std::string>& paths);

}  // namespace placekb::ingest
