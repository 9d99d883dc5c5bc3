// What an ingest call reports while it runs (ingest_paths, ingest/ingest.cpp): the tally of
// outcomes so far, the progress line on stderr (Options::progress), and the message of an
// interrupted call, kept apart from the parsing and writing threads they describe.
#pragma once

#include <fmt/format.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "ingest/ingest.h"

namespace placekb::ingest {

// What the call has done so far: the true counts for the progress display and for the
// message of an interrupted call.
struct Tally {
  size_t total = 0;      // candidates found
  size_t index = 0;      // the candidate being worked on
  std::string name;      // its episode name (the file id until it is parsed)
  bool writing = false;  // between Writer::begin and the end of finish
  size_t written = 0, unchanged = 0, failed = 0;  // outcomes so far
  uint64_t events = 0, samples = 0;               // of the episodes written
  uint64_t cur_events = 0, cur_samples = 0;       // of the episode being written
  size_t done() const { return written + unchanged + failed; }
};

// Progress on stderr (Options::progress): one line rewritten in place on a terminal, or a
// plain line every few seconds for a log.
class Progress {
  using Clock = std::chrono::steady_clock;

 public:
  Progress(const Options& o, const Tally& t)
      : mode_(o.progress),
        interval_(o.progress_seconds > 0                      ? o.progress_seconds
                  : o.progress == Options::Progress::Terminal ? 0.25
                                                              : 5.0),
        tally_(t),
        start_(Clock::now()),
        last_(start_) {}
  ~Progress() { clear(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // force: redraw the terminal line now (a new episode); lines keep their period.
  void update(bool force = false) {
    if (mode_ == Options::Progress::Off) return;
    const auto now = Clock::now();
    const bool due = now - last_ >= std::chrono::duration<double>(interval_);
    if (mode_ == Options::Progress::Terminal) {
      if (!force && !due) return;
      last_ = now;
      shown_ = true;
      std::fprintf(stderr, "\r\033[K%s", text(now).c_str());
    } else {
      if (!due) return;
      last_ = now;
      std::fprintf(stderr, "placekb ingest: %s\n", text(now).c_str());
    }
    std::fflush(stderr);
  }
  // Takes the terminal line away, before a line goes to stdout or the call ends.
  void clear() {
    if (!shown_) return;
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
    shown_ = false;
  }

 private:
  std::string text(Clock::time_point now) const {
    const Tally& t = tally_;
    const uint64_t events = t.events + (t.writing ? t.cur_events : 0);
    const uint64_t samples = t.samples + (t.writing ? t.cur_samples : 0);
    return fmt::format(
        "{} of {} episodes done, {} events, {} pose samples so far; {} '{}' ({:.0f} s)", t.done(),
        t.total, events, samples, t.writing ? "writing" : "reading", t.name,
        std::chrono::duration<double>(now - start_).count());
  }
  Options::Progress mode_;
  double interval_;
  const Tally& tally_;
  Clock::time_point start_, last_;
  bool shown_ = false;
};

// The message of an interrupted call: where it stopped, what was rolled back, what landed.
std::string interrupted_message(const Tally& t, bool keep_going);

}  // namespace placekb::ingest
