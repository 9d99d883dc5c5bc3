// placekb::ingest — RobCoG logs into the store.
//
// Input files are grouped into episodes by id (SPEC §1): EventData_<id>.json|.owl with
// an optional RawData_<id>.json, or <id>_EventData.owl with <id>_RawData.json, or a lone
// JSON with "format": "robcog-events/1". Directories are walked recursively; other files
// are reported once in Report::skipped and are not errors.
//
// Each episode is written in one transaction: it lands whole or not at all. Identical
// content (same content hash) is a no-op; different content under an existing episode
// name is an Error(Conflict) unless Options::replace.
//
// Parsing runs on Options::jobs threads; one writer thread owns the Store.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "db/store.h"

namespace placekb::ingest {

struct Options {
  // Used when the log names none (OWL logs never do).
  std::string kitchen = "KITCHEN";
  std::string human = "UNKNOWN";
  std::string context = "UNKNOWN";
  std::string table = "UNKNOWN";
  bool replace = false;
  bool keep_going = false;  // report and skip bad episodes instead of stopping
  int jobs = 1;
  bool progress = false;  // progress lines on stderr
};

struct EpisodeResult {
  enum class Status { Added, Unchanged, Replaced, Failed };
  std::string name;  // episode name (or the file id when parsing failed early)
  Status status = Status::Added;
  std::string error;  // one line: file, offset or line, what was expected
  int64_t episode_id = 0;
  uint64_t entities = 0, events = 0, samples = 0;
};

struct Report {
  std::vector<EpisodeResult> episodes;
  std::vector<std::string> skipped;  // files that are not RobCoG logs
};

// Ingests files and directories. Without keep_going, the first bad episode throws
// Error(InvalidInput or Conflict) and nothing of that episode is written (episodes
// before it that already committed stay). With keep_going, failures are in the Report.
Report ingest_paths(const db::Store& store, const std::vector<std::string>& paths,
                    const Options& opts);

}  // namespace placekb::ingest
