// placekb::ingest — RobCoG logs into the store.
//
// Input files are grouped into episodes by id (SPEC §1): EventData_<id>.json|.owl with
// an optional RawData_<id>.json, or <id>_EventData.owl with <id>_RawData.json, or a lone
// JSON with "format": "robcog-events/1". Directories are walked recursively; other files
// are reported once in Report::skipped and are not errors.
//
// Each episode is written in one transaction: it lands whole or not at all. Identical
// content (same content hash) is a no-op; different content under an existing episode
// name is an Error(Conflict) unless Options::replace (then the old episode and everything
// it owns is deleted and the new one written, in the same transaction).
//
// The content hash covers the event log's and the pose stream's bytes and the effective
// kitchen/human/context/table (so re-ingesting with another --human is a conflict, not a
// silent no-op). File paths do not enter it.
//
// Without keep_going, one call is all-or-nothing: the first bad episode throws and the
// store is left exactly as it was before the call (SPEC §1.5). With keep_going, each
// episode commits on its own and failures are listed in the Report.
//
// With jobs > 1, Options::jobs threads parse event logs and pose streams; the calling
// thread is the one writer and owns the Store. Rows (and their ids) are the same as with
// jobs == 1: episodes are written in the same order (sorted by directory, then id).
// Pose streams are read in bounded windows, so memory does not grow with the file size.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "db/ontology.h"
#include "db/store.h"

namespace placekb::ingest {

struct EpisodeResult {
  enum class Status { Added, Unchanged, Replaced, Failed };
  std::string name;  // episode name (or the file id when parsing failed early)
  Status status = Status::Added;
  std::string error;  // one line: file, offset or line, what was expected
  int64_t episode_id = 0;
  uint64_t entities = 0, events = 0, samples = 0;
};

struct Options {
  // Used when the log names none (OWL logs never do).
  std::string kitchen = "KITCHEN";
  std::string human = "UNKNOWN";
  std::string context = "UNKNOWN";
  std::string table = "UNKNOWN";
  bool replace = false;
  bool keep_going = false;  // report and skip bad episodes instead of stopping
  int jobs = 1;
  // Progress on stderr, with the run's true counts so far (episodes done of those found,
  // events and pose samples written): Terminal rewrites one line in place (at most 4 times
  // a second), Lines prints a plain line every progress_seconds (for a log or a pipe).
  enum class Progress { Off, Terminal, Lines };
  Progress progress = Progress::Off;
  double progress_seconds = 0;  // 0: 0.25 s on a terminal, 5 s for lines
  // Told of each outcome as it happens, in write order: an added or replaced episode once
  // it is written (with keep_going: committed; without, it lands when the whole call
  // commits), an unchanged one when it is recognised, a failed one (keep_going) when it
  // fails; and each skipped file ("path: reason"). The Report lists them all again.
  std::function<void(const EpisodeResult&)> on_episode;
  std::function<void(const std::string&)> on_skipped;
  // Called for every added or replaced episode inside its transaction, just before it
  // commits: the CLI and the Prolog layer extract the episode's placements here, so no
  // crash can leave an episode without them. An Error thrown here fails that episode
  // like a parse error (rolled back; reported and skipped with keep_going).
  std::function<void(const db::Store&, int64_t episode_id)> before_commit;
  // Internal knobs (0 = default), for tests of window boundaries and for benchmarks:
  size_t rawdata_window = 0;  // bytes per pose-stream read window (default 8 MiB)
  size_t rawdata_batch = 0;   // simdjson document-stream batch (default 1 MiB, largest frame)
};

// An ontology file (SPEC §9): its file name and named classes.
struct OntologyResult {
  std::string name;
  db::OntologyStatus status = db::OntologyStatus::Added;
  uint64_t classes = 0;
};

struct Report {
  std::vector<EpisodeResult> episodes;
  std::vector<OntologyResult> ontologies;
  std::vector<std::string> skipped;  // files that are not RobCoG logs
  std::vector<std::string> paired;   // event logs named alone, paired with RawData beside
  // One line per path argument under which no episode was found: "no RobCoG logs found in
  // PATH (...)", with a hint at `placekb import-csv` where the path holds CSV files.
  std::vector<std::string> no_logs;
};

// Ingests files and directories. Without keep_going, the first bad episode throws
// Error(InvalidInput or Conflict) and nothing of this call is written. With keep_going,
// failures are in the Report (status Failed, error = the one-line message).
// Once placekb::interrupted() (base/interrupt.h: the CLI's SIGINT/SIGTERM handler), it
// stops before the next episode or pose batch, rolls back what is not committed (the
// episode being written; without keep_going the whole call) and throws
// Error(Interrupted) saying which episode was rolled back and how many landed.
// REQUIRES: no transaction open on store (ingest opens its own).
Report ingest_paths(const db::Store& store, const std::vector<std::string>& paths,
                    const Options& opts);

}  // namespace placekb::ingest
