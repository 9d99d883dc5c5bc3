// The tally and progress line of an ingest call; ingest/progress.h says what they are for.
#include "ingest/progress.h"

#include <fmt/format.h>

#include <string>

#include "base/interrupt.h"

namespace placekb::ingest {

std::string interrupted_message(const Tally& t, bool keep_going) {
  const std::string sig = signal_name(interrupt_signal());
  std::string where;
  if (t.writing) {
    where = fmt::format("while writing episode '{}' ({} of {})", t.name, t.index + 1, t.total);
  } else if (t.index < t.total) {
    where = fmt::format("before episode {} of {} ('{}')", t.index + 1, t.total, t.name);
  } else {
    where = "before its first episode";
  }
  if (keep_going) {
    return fmt::format(
        "interrupted by {} {}{}; {} episode(s) landed, {} unchanged, {} failed, {} not "
        "ingested (run the same command again for them)",
        sig, where, t.writing ? ", which was rolled back" : "", t.written, t.unchanged, t.failed,
        t.total - t.done());
  }
  return fmt::format(
      "interrupted by {} {}: rolled back the whole run, as without --keep-going an ingest is "
      "one transaction; none of its episodes landed ({} reported as written are not in the "
      "store, which is as it was)",
      sig, where, t.written);
}

}  // namespace placekb::ingest
