#include "ingest/ingest.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <thread>

#include "base/error.h"
#include "base/interrupt.h"
#include "ingest/event_json.h"
#include "ingest/event_owl.h"
#include "ingest/files.h"
#include "ingest/hash.h"
#include "ingest/progress.h"
#include "ingest/rawdata.h"
#include "ingest/writer.h"

namespace placekb::ingest {
namespace {

using Clock = std::chrono::steady_clock;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(Error::Kind::InvalidInput,
                fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(Error::Kind::InvalidInput, fmt::format("{}: read error", path));
  return std::move(ss).str();
}

// A parsed event log, ready for the writer.
struct Parsed {
  bool skip = false;
  std::optional<db::Ontology> ontology;  // an OWL file without an experiment (SPEC §9)
  std::string skip_reason;
  Episode ep;
  EpisodeSource src;
};

constexpr uintmax_t kMaxLoneJson = 256u << 20;

Parsed parse_candidate(const Candidate& c, const Options& opts) {
  Parsed p;
  if (c.format == LogFormat::LoneJson) {
    std::error_code ec;
    auto size = std::filesystem::file_size(c.event_path, ec);
    if (!ec && size > kMaxLoneJson) {
      p.skip = true;
      p.skip_reason = "not a RobCoG log (too large for an event log)";
      return p;
    }
  }
  std::string bytes = read_file(c.event_path);
  if (c.format == LogFormat::Owl || c.format == LogFormat::LoneOwl) {
    OwlDocument doc = parse_owl(c.event_path, bytes, c.id);
    // Named like an event log, it is one (SPEC §11): never an ontology, never empty.
    if (c.format == LogFormat::Owl && !doc.has_experiment) {
      throw Error(Error::Kind::InvalidInput,
                  fmt::format("{}: no experiment individual (a file named like an event log needs "
                              "an individual of knowrob:UnrealExperiment, knowrob:AmevaExperiment "
                              "or another *Experiment class; an ontology is named otherwise, "
                              "e.g. {}.owl)",
                              c.event_path, c.id));
    }
    if (doc.ontology) {
      p.ontology = std::move(doc.ontology);
      p.ontology->content_hash = "xxh64:" + hex64(hash_bytes(bytes.data(), bytes.size()));
      return p;
    }
    if (c.format == LogFormat::LoneOwl && !doc.has_experiment) {
      p.skip = true;
      p.skip_reason = "not a RobCoG log (an OWL file without an experiment or classes)";
      return p;
    }
    p.ep = std::move(*doc.episode);
  } else {
    auto r = parse_event_json(c.event_path, bytes, c.id, c.format == LogFormat::LoneJson);
    if (!r.is_event_log) {
      p.skip = true;
      p.skip_reason = "not a RobCoG log: " + r.not_a_log_reason;
      return p;
    }
    p.ep = std::move(r.episode);
  }
  Episode& ep = p.ep;
  // Without an explicit span, the episode spans its events.
  if (!ep.start || !ep.end) {
    std::optional<double> lo, hi;
    for (const Event& e : ep.events) {
      lo = lo ? std::min(*lo, e.start) : e.start;
      hi = hi ? std::max(*hi, e.end) : e.end;
    }
    if (!ep.start) ep.start = lo;
    if (!ep.end) ep.end = hi;
  }
  p.src.kitchen = ep.kitchen.value_or(opts.kitchen);
  p.src.human = ep.human.value_or(opts.human);
  p.src.context = ep.context.value_or(opts.context);
  p.src.table = ep.table.value_or(opts.table);
  p.src.event_path = c.event_path;
  p.src.raw_path = c.raw_path;
  p.src.event_hash = hash_bytes(bytes.data(), bytes.size());
  return p;
}

RawDataOptions raw_options(const Options& opts) {
  RawDataOptions r;
  if (opts.rawdata_window) r.window = opts.rawdata_window;
  if (opts.rawdata_batch) r.batch = opts.rawdata_batch;
  return r;
}

// One call's shared state: where outcomes go (the report, the caller's callbacks, the
// tally) and the progress display.
struct Run {
  Run(Writer& w, const Options& o, Report& r, size_t candidates, size_t args)
      : writer(w), opts(o), report(r), progress(o, tally), found(args, false) {
    tally.total = candidates;
  }
  Writer& writer;
  const Options& opts;
  Report& report;
  Tally tally;
  Progress progress;
  std::vector<bool> found;  // per path argument: an episode (or a failed one) came from it

  void skipped(std::string line) {
    if (opts.on_skipped) {
      progress.clear();
      opts.on_skipped(line);
    }
    report.skipped.push_back(std::move(line));
  }
  void outcome(const EpisodeResult& r) {
    Tally& t = tally;
    switch (r.status) {
      case EpisodeResult::Status::Added:
      case EpisodeResult::Status::Replaced:
        ++t.written;
        t.events += r.events;
        t.samples += r.samples;
        break;
      case EpisodeResult::Status::Unchanged:
        ++t.unchanged;
        break;
      case EpisodeResult::Status::Failed:
        ++t.failed;
        break;
    }
    t.writing = false;
    t.cur_events = t.cur_samples = 0;
    report.episodes.push_back(r);
    if (opts.on_episode) {
      progress.clear();
      opts.on_episode(r);
    }
  }
};

EpisodeResult failed(const std::string& name, const std::exception& e) {
  EpisodeResult r;
  r.name = name;
  r.status = EpisodeResult::Status::Failed;
  r.error = e.what();
  return r;
}

// ---- one episode -----------------------------------------------------------------------

// Where one episode's pose batches come from: the writing thread's own reader (one thread)
// or a parser thread's queue (N threads).
struct PoseSource {
  using Sink = std::function<void(PoseBatch&, uint64_t samples_so_far)>;
  // Hands every batch of the episode's pose stream to the sink, in order; returns the
  // stream's content hash. Throws what reading the stream threw.
  std::function<std::optional<uint64_t>(const Sink&)> stream;
  // The stream will not be read (the episode is unchanged or failed).
  std::function<void()> cancel;
};

// The flow of one candidate, the same for one thread and for N: parse (or take the parsed
// result, rethrowing its error), skip what is no log, begin the episode (unchanged content
// ends there), write its pose batches, finish. A failed episode is rolled back and either
// thrown or, with keep_going, reported. An interrupt (checked before the episode, before
// each pose batch and before it commits) is always thrown.
void write_episode(Run& run, size_t i, const Candidate& c, const std::function<Parsed&()>& parse,
                   const PoseSource& poses) {
  Tally& t = run.tally;
  t.index = i;
  t.name = c.id;
  t.writing = false;
  Writer& writer = run.writer;
  try {
    check_interrupt();
    Parsed& p = parse();
    if (p.skip) {
      run.skipped(fmt::format("{}: {}", c.event_path, p.skip_reason));
      if (!c.raw_path.empty())
        run.skipped(fmt::format("{}: its event log was skipped", c.raw_path));
      return;
    }
    run.found[c.arg] = true;
    if (c.raw_arg) run.found[*c.raw_arg] = true;
    if (p.ontology) {
      OntologyResult r;
      r.name = p.ontology->name;
      r.classes = p.ontology->classes.size();
      r.status = db::store_ontology(writer.store(), *p.ontology, run.opts.replace);
      run.report.ontologies.push_back(std::move(r));
      if (t.total > 0) --t.total;  // an OWL file found to be an ontology is not an episode
      poses.cancel();
      return;
    }
    t.name = p.ep.name;
    run.progress.update(true);
    auto status = writer.begin(p.ep, p.src, [&] { return hash_file(c.raw_path); });
    if (status == EpisodeResult::Status::Unchanged) {
      poses.cancel();
      EpisodeResult r;
      r.name = t.name;
      r.status = status;
      run.outcome(r);
      return;
    }
    t.writing = true;
    t.cur_events = p.ep.events.size();
    t.cur_samples = 0;
    std::optional<uint64_t> raw_hash;
    if (!c.raw_path.empty()) {
      raw_hash = poses.stream([&](PoseBatch& b, uint64_t) {
        check_interrupt();
        t.cur_samples += b.samples.size();
        writer.add(b);
        run.progress.update();
      });
    }
    check_interrupt();
    run.outcome(writer.finish(raw_hash));
  } catch (const Error& e) {
    poses.cancel();
    writer.abort();
    if (!run.opts.keep_going || interrupted()) throw;
    run.found[c.arg] = true;  // a bad log is still a log
    if (c.raw_arg) run.found[*c.raw_arg] = true;
    run.outcome(failed(t.name, e));
  }
}

// ---- one thread ------------------------------------------------------------------------
void run_inline(const std::vector<Candidate>& cands, Run& run) {
  const Options& opts = run.opts;
  for (size_t i = 0; i < cands.size(); ++i) {
    const Candidate& c = cands[i];
    Parsed p;
    PoseSource poses{[&](const PoseSource::Sink& sink) -> std::optional<uint64_t> {
                       RawDataReader reader(c.raw_path, p.ep.entities, raw_options(opts));
                       reader.run([&](PoseBatch& b) {
                         sink(b, reader.samples());
                         return true;
                       });
                       return reader.content_hash();
                     },
                     [] {}};
    write_episode(
        run, i, c,
        [&]() -> Parsed& {
          p = parse_candidate(c, opts);
          return p;
        },
        poses);
  }
}

// ---- N parser threads, one writer ------------------------------------------------------
struct Job {
  enum class State { Pending, Parsed, Failed };
  enum class Go { Wait, Stream, Cancel };
  State state = State::Pending;
  Go go = Go::Wait;
  Parsed parsed;
  std::exception_ptr error;  // parse error, or pose stream error once done
  std::deque<PoseBatch> queue;
  bool done = false;  // the pose stream is finished (or was cancelled)
  std::optional<uint64_t> raw_hash;
  uint64_t samples = 0;
};

constexpr size_t kQueueBatches = 4;  // bounded: at most this many batches wait per episode

void run_parallel(const std::vector<Candidate>& cands, Run& run) {
  const Options& opts = run.opts;
  std::vector<Job> jobs(cands.size());
  std::mutex mu;
  std::condition_variable cv;
  std::atomic<size_t> next{0};
  bool cancel_all = false;

  auto worker = [&]() {
    for (;;) {
      size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return;
      Job& j = jobs[i];
      const Candidate& c = cands[i];
      Parsed p;
      std::exception_ptr err;
      try {
        p = parse_candidate(c, opts);
      } catch (...) {
        err = std::current_exception();
      }
      {
        std::unique_lock lock(mu);
        if (err) {
          j.error = err;
          j.state = Job::State::Failed;
        } else {
          j.parsed = std::move(p);
          j.state = Job::State::Parsed;
        }
        cv.notify_all();
        if (err || j.parsed.skip || c.raw_path.empty()) continue;
        cv.wait(lock, [&] { return j.go != Job::Go::Wait || cancel_all; });
        if (j.go != Job::Go::Stream || cancel_all) {
          j.done = true;
          cv.notify_all();
          continue;
        }
      }
      std::exception_ptr stream_err;
      std::optional<uint64_t> hash;
      try {
        RawDataReader reader(c.raw_path, jobs[i].parsed.ep.entities, raw_options(opts));
        bool complete = reader.run([&](PoseBatch& b) {
          std::unique_lock lock(mu);
          cv.wait(lock, [&] {
            return j.queue.size() < kQueueBatches || j.go == Job::Go::Cancel || cancel_all;
          });
          if (j.go == Job::Go::Cancel || cancel_all) return false;
          j.queue.push_back(std::move(b));
          j.samples = reader.samples();
          cv.notify_all();
          return true;
        });
        if (complete) hash = reader.content_hash();
      } catch (...) {
        stream_err = std::current_exception();
      }
      std::unique_lock lock(mu);
      j.error = stream_err;
      j.raw_hash = hash;
      j.done = true;
      cv.notify_all();
    }
  };

  size_t nthreads = std::min<size_t>(static_cast<size_t>(std::max(opts.jobs, 1)), jobs.size());
  std::vector<std::thread> threads;
  for (size_t t = 0; t < nthreads; ++t) threads.emplace_back(worker);
  auto stop = [&]() {
    {
      std::lock_guard lock(mu);
      cancel_all = true;
      cv.notify_all();
    }
    for (auto& t : threads) t.join();
    threads.clear();
  };

  try {
    for (size_t i = 0; i < jobs.size(); ++i) {
      Job& j = jobs[i];
      const Candidate& c = cands[i];
      {
        std::unique_lock lock(mu);
        cv.wait(lock, [&] { return j.state != Job::State::Pending; });
      }
      auto go = [&](Job::Go g) {
        std::lock_guard lock(mu);
        j.go = g;
        cv.notify_all();
      };
      PoseSource poses{[&](const PoseSource::Sink& sink) -> std::optional<uint64_t> {
                         go(Job::Go::Stream);
                         for (;;) {
                           PoseBatch b;
                           uint64_t seen = 0;
                           {
                             std::unique_lock lock(mu);
                             cv.wait(lock, [&] { return !j.queue.empty() || j.done; });
                             if (j.queue.empty()) break;  // done
                             b = std::move(j.queue.front());
                             j.queue.pop_front();
                             seen = j.samples;
                             cv.notify_all();
                           }
                           sink(b, seen);
                         }
                         if (j.error) std::rethrow_exception(j.error);
                         return j.raw_hash;
                       },
                       [&] { go(Job::Go::Cancel); }};
      write_episode(
          run, i, c,
          [&]() -> Parsed& {
            if (j.state == Job::State::Failed) std::rethrow_exception(j.error);
            return j.parsed;
          },
          poses);
      std::lock_guard lock(mu);
      j.parsed = Parsed{};  // free the episode's memory
      j.queue.clear();
    }
  } catch (...) {
    stop();
    throw;
  }
  stop();
}

}  // namespace

Report ingest_paths(const db::Store& store, const std::vector<std::string>& paths,
                    const Options& opts) {
  if (store.read_only()) {
    throw Error(Error::Kind::Permission, fmt::format("{}: the store is read-only", store.path()));
  }
  Discovery disc = discover(paths);
  Report report;
  // Without keep_going the whole call is one transaction: a bad episode leaves the store
  // exactly as it was. With keep_going every episode commits on its own.
  std::optional<db::Transaction> all;
  if (!opts.keep_going) all.emplace(store);
  std::optional<Writer> writer;
  writer.emplace(store, opts, /*per_episode_txn=*/opts.keep_going);
  Run run(*writer, opts, report, disc.candidates.size(), paths.size());
  for (auto& line : disc.skipped) run.skipped(std::move(line));
  report.paired = disc.paired;
  try {
    if (opts.jobs <= 1) {
      run_inline(disc.candidates, run);
    } else {
      run_parallel(disc.candidates, run);
    }
  } catch (const std::exception&) {
    if (!interrupted()) throw;
    run.progress.clear();
    writer.reset();
    all.reset();  // roll back before saying so
    throw Error(Error::Kind::Interrupted, interrupted_message(run.tally, opts.keep_going));
  }
  writer.reset();
  if (all) all->commit();
  run.progress.clear();
  for (size_t a = 0; a < paths.size(); ++a) {
    if (run.found[a]) continue;
    const ArgFiles& f = disc.args[a];
    std::string why;
    if (!f.directory && f.csv) {
      why = fmt::format(
          ": it is a CSV file; placement CSVs are imported with `placekb import-csv {}`", paths[a]);
    } else if (f.directory && f.files == 0) {
      why = " (the directory is empty)";
    } else {
      why =
          " (expected EventData_<id>.json or .owl, <id>_EventData.owl, <id>_ED.owl, or a JSON "
          "file with "
          "\"format\": \"robcog-events/1\")";
      if (f.csv) {
        why +=
            fmt::format("; its {} CSV file(s) are imported with `placekb import-csv FILE`", f.csv);
      }
    }
    report.no_logs.push_back(fmt::format("no RobCoG logs found in {}{}", paths[a], why));
  }
  return report;
}

}  // namespace placekb::ingest
