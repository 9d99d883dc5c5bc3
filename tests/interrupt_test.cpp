// SIGINT and SIGTERM (SPEC §11, issue 15 item 8): an interrupted command says so, rolls back
// what it has not committed, and exits 128 + the signal; ingest reports each episode as it
// lands, and shows progress with true counts on a terminal and as periodic lines in a pipe.
//
// The CLI cases run `placekb ingest` on two small generated episodes followed by one
// ('zz_big', last in write order) whose pose stream takes seconds, read its output while it
// runs, and send the signal once the first episode is reported: so the signal always lands
// in the big episode (or, with --keep-going, in the second small one).
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <thread>

#include "base/interrupt.h"
#include "ingest/ingest.h"
#include "learner/learn.h"
#include "reasoner/csv.h"
#include "tests/child_process.h"
#include "tests/fault_support.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;

namespace {

constexpr int kBigFrames = 120000;  // x 4 actors: 480k pose samples, about 40 MB

// Writes the big episode into dir: an event log and a pose stream of kBigFrames frames.
void write_big_episode(const std::string& dir) {
  write_file(dir + "/EventData_zz_big.json",
             R"({"format": "robcog-events/1", "episode": "zz_big", "entities": [)"
             R"({"id": "Cup_1", "class": "Cup"}, {"id": "Bowl_1", "class": "Bowl"},)"
             R"({"id": "Spoon_1", "class": "Spoon"}, {"id": "RightHand_1", "class": "RightHand",)"
             R"( "kind": "hand"}], "events": []})");
  std::string raw;
  raw.reserve(static_cast<size_t>(kBigFrames) * 400);
  const char* actors[] = {"Cup_1", "Bowl_1", "Spoon_1", "RightHand_1"};
  for (int f = 0; f < kBigFrames; ++f) {
    fmt::format_to(std::back_inserter(raw), R"({{"timestamp": {:.3f}, "actors": [)", f * 0.01);
    for (int a = 0; a < 4; ++a) {
      fmt::format_to(std::back_inserter(raw),
                     R"({}{{"name": "{}", "pos": {{"x": {:.4f}, "y": {:.4f}, "z": 0.85}}, )"
                     R"("rot": {{"w": 1, "x": 0, "y": 0, "z": 0}}}})",
                     a ? ", " : "", actors[a], 0.001 * (f % 1000), 0.002 * a);
    }
    raw += "]}\n";
  }
  write_file(dir + "/RawData_zz_big.json", raw);
}

struct Input {
  std::string data;                                // the directory to ingest
  std::map<std::string, EpisodeCounts> reference;  // the small episodes, ingested whole
};

Input make_input(const TempDir& dir, bool big = true) {
  Input in;
  in.data = dir.file("data");
  REQUIRE(run({kPlacekbExe, "generate", "--out", in.data, "--episodes", "2", "--seed", "5"},
              dir.file("gen.txt")) == 0);
  std::string ref = dir.file("ref.db");
  REQUIRE(run({kPlacekbExe, "ingest", in.data, "--db", ref}, dir.file("ref.txt")) == 0);
  in.reference = episode_counts(db::Store::open(ref, {.read_only = true}));
  REQUIRE(in.reference.size() == 2);
  if (big) write_big_episode(in.data);
  return in;
}

bool has_line(const std::string& text, const std::string& start) {
  return text.rfind(start, 0) == 0 || text.find("\n" + start) != std::string::npos;
}

// The store after an interrupted run: intact, only whole episodes of the reference, never
// the big one, and no write-ahead log left behind (the connection closed and checkpointed).
std::map<std::string, EpisodeCounts> check_store(const std::string& db, const Input& in) {
  CHECK_FALSE(std::filesystem::exists(db + "-wal"));
  return check_whole_episodes(db::Store::open(db), in.reference);
}

}  // namespace

TEST_CASE("SIGINT during a plain ingest: reported, the whole run rolled back, exit 130") {
  TempDir dir("interrupt_plain");
  Input in = make_input(dir);
  std::string db = dir.file("kb.db");
  Child c({kPlacekbExe, "ingest", in.data, "--db", db});
  // Plain ingest streams its lines too: the small episodes are reported while it runs.
  const auto added = [&] {
    size_t n = 0;
    for (size_t at = 0; (at = c.out.find("added ", at)) != std::string::npos; ++at) ++n;
    return n;
  };
  REQUIRE(c.read_until([&] { return added() == 2; }, 300));
  REQUIRE(c.running());
  c.signal(SIGINT);
  int rc = c.wait();
  INFO("stdout:\n" << c.out << "\nstderr:\n" << c.err);
  CHECK(rc == 130);
  CHECK(std::regex_search(c.err, std::regex("placekb ingest: interrupted by SIGINT (while writing "
                                            "episode 'zz_big' \\(3 of 3\\)|before episode 3 of "
                                            "3 \\('zz_big'\\)): rolled back the whole run")));
  CHECK(c.err.find("none of its episodes landed (2 reported as written") != std::string::npos);
  CHECK(check_store(db, in).empty());  // without --keep-going, one transaction
}

TEST_CASE("SIGTERM during --keep-going ingest: the landed episodes stay, exit 143") {
  TempDir dir("interrupt_keep");
  Input in = make_input(dir);
  std::string db = dir.file("kb.db");
  for (const char* jobs : {"1", "2"}) {
    DYNAMIC_SECTION("--jobs " << jobs) {
      Child c({kPlacekbExe, "ingest", in.data, "--db", db, "--keep-going", "--jobs", jobs});
      // "added" lines arrive as episodes commit, not at the end.
      REQUIRE(c.read_until([&] { return has_line(c.out, "added "); }, 300));
      REQUIRE(c.running());
      c.signal(SIGTERM);
      int rc = c.wait();
      INFO("stdout:\n" << c.out << "\nstderr:\n" << c.err);
      CHECK(rc == 143);
      // Between two episodes it is "before episode N of 3"; the window is microseconds.
      CHECK(
          std::regex_search(c.err, std::regex("placekb ingest: interrupted by SIGTERM (while "
                                              "writing episode '[^']+' \\([23] of 3\\), "
                                              "which was rolled back|before episode [23] of 3)")));
      auto got = check_store(db, in);
      CHECK(got.size() >= 1);
      CHECK(c.err.find(fmt::format("; {} episode(s) landed", got.size())) != std::string::npos);
      // Every episode reported as added is in the store.
      for (const auto& [name, counts] : in.reference)
        CHECK(has_line(c.out, "added " + name + ":") == (got.count(name) == 1));
      // The next run completes the store.
      REQUIRE(run({kPlacekbExe, "ingest", in.data, "--db", db}, dir.file("rest.txt")) == 0);
      CHECK(episode_counts(db::Store::open(db, {.read_only = true})).size() == 3);
      for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
    }
  }
}

TEST_CASE("piped ingest prints periodic progress lines with true counts") {
  TempDir dir("progress_lines");
  Input in = make_input(dir);
  std::string db = dir.file("kb.db");
  // The big episode takes well under a second on a fast machine: a short period, so that
  // several lines fall inside it.
  Child c({kPlacekbExe, "ingest", in.data, "--db", db}, {"PLACEKB_PROGRESS_SECONDS=0.02"});
  int rc = c.wait();
  INFO("stdout:\n" << c.out << "\nstderr:\n" << c.err);
  REQUIRE(rc == 0);
  std::regex line(
      R"(placekb ingest: (\d+) of 3 episodes done, (\d+) events, (\d+) pose samples so far; )"
      R"((writing|reading) '([^']*)')");
  uint64_t small_samples = 0;
  for (const auto& [name, counts] : in.reference) small_samples += std::get<3>(counts);
  int lines = 0, in_big = 0;
  uint64_t last = 0;
  for (auto it = std::sregex_iterator(c.err.begin(), c.err.end(), line);
       it != std::sregex_iterator(); ++it) {
    ++lines;
    const uint64_t samples = std::stoull((*it)[3]);
    CHECK(samples >= last);  // counts of the whole run, never reset per episode
    last = samples;
    if ((*it)[5] == "zz_big" && (*it)[4] == "writing") {
      ++in_big;
      CHECK((*it)[1] == "2");
      CHECK(samples > small_samples);  // the small episodes' samples and the big one's so far
      CHECK(samples <= small_samples + 4 * kBigFrames);
    }
  }
  CHECK(lines >= 2);
  CHECK(in_big >= 1);
}

TEST_CASE("ingest on a terminal rewrites one progress line with true counts") {
  TempDir dir("progress_tty");
  Input in = make_input(dir);
  std::string db = dir.file("kb.db");
  // The period shortened as for the lines, so that the big episode gets several redraws.
  Child c({kPlacekbExe, "ingest", in.data, "--db", db}, {"PLACEKB_PROGRESS_SECONDS=0.02"},
          /*stderr_tty=*/true);
  if (!c.tty_ok()) {
    WARN("SKIPPED: no pseudo-terminal on this machine");
    return;
  }
  int rc = c.wait();
  INFO("stderr:\n" << c.err);
  REQUIRE(rc == 0);
  std::regex line(
      R"(\r\x1b\[K(\d+) of 3 episodes done, (\d+) events, (\d+) pose samples so far; writing 'zz_big')");
  uint64_t small_samples = 0;
  for (const auto& [name, counts] : in.reference) small_samples += std::get<3>(counts);
  int shown = 0, grown = 0;
  for (auto it = std::sregex_iterator(c.err.begin(), c.err.end(), line);
       it != std::sregex_iterator(); ++it) {
    ++shown;
    CHECK((*it)[1] == "2");
    const uint64_t samples = std::stoull((*it)[3]);
    CHECK(samples >= small_samples);
    CHECK(samples <= small_samples + 4 * kBigFrames);
    grown += samples > small_samples;  // the big episode's own samples, counted as they land
  }
  CHECK(shown >= 2);  // the first draw, then updates as the big episode's samples land
  CHECK(grown >= 1);
  CHECK(c.err.find("\n") == std::string::npos);  // no line of its own: rewritten in place
}

TEST_CASE("SIGINT while ingest waits for another writer: it stops at once, not after the timeout") {
  TempDir dir("interrupt_busy");
  Input in = make_input(dir, /*big=*/false);
  std::string db = dir.file("kb.db");
  auto holder = db::Store::open(db);
  std::optional<db::Transaction> lock;
  lock.emplace(holder);  // BEGIN IMMEDIATE: the write lock, held by this process
  Child c({kPlacekbExe, "ingest", in.data, "--db", db});
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // it is waiting by now
  REQUIRE(c.running());
  const auto sent = std::chrono::steady_clock::now();
  c.signal(SIGINT);
  int rc = c.wait();
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  INFO("stdout:\n" << c.out << "\nstderr:\n" << c.err);
  CHECK(rc == 130);
  CHECK(took < 5);  // the busy timeout is 10 s: the wait itself heeds the interrupt
  CHECK(c.err.find("placekb ingest: interrupted by SIGINT") != std::string::npos);
  lock.reset();
  CHECK(episode_counts(holder).empty());
  REQUIRE(run({kPlacekbExe, "ingest", in.data, "--db", db}, dir.file("again.txt")) == 0);
  CHECK(episode_counts(holder).size() == 2);
}

TEST_CASE("an interrupt stops ingest_paths before the next episode, and says what landed") {
  TempDir dir("interrupt_api");
  Input in = make_input(dir, /*big=*/false);
  for (bool keep_going : {false, true}) {
    DYNAMIC_SECTION("keep_going " << keep_going) {
      auto s = db::Store::open(dir.file(keep_going ? "k.db" : "p.db"));
      ingest::Options o;
      o.keep_going = keep_going;
      int seen = 0;
      o.on_episode = [&](const ingest::EpisodeResult&) {
        if (++seen == 1) request_interrupt(SIGINT);  // as the CLI's handler does
      };
      std::string msg;
      try {
        ingest::ingest_paths(s, {in.data}, o);
        FAIL("not interrupted");
      } catch (const Error& e) {
        CHECK(e.kind() == Error::Kind::Interrupted);
        msg = e.what();
      }
      request_interrupt(0);
      CHECK(seen == 1);
      auto got = episode_counts(s);
      CHECK(orphans(s) == 0);
      if (keep_going) {
        CHECK(got.size() == 1);  // the first committed on its own
        CHECK(msg.find("interrupted by SIGINT before episode 2 of 2") != std::string::npos);
        CHECK(msg.find("1 episode(s) landed, 0 unchanged, 0 failed, 1 not ingested") !=
              std::string::npos);
      } else {
        CHECK(got.empty());
        CHECK(msg.find("rolled back the whole run") != std::string::npos);
      }
    }
  }
}

TEST_CASE("an interrupt stops learn before its next fit, and no model changes") {
  TempDir dir("interrupt_learn");
  auto s = db::Store::open(dir.file("kb.db"));
  std::string csv = dir.file("p.csv");
  std::string text = std::string(reasoner::kCsvHeader) + "\n";
  for (int i = 0; i < 40; ++i) {
    text += fmt::format(
        "KITCHEN,THOMAS,BREAKFAST,{},SinkArea,{},0.5,0,IslandArea,{},{},1.57,right,"
        "rectangular_table\n",
        i % 2 ? "Cup" : "Bowl", 1 + 0.01 * i, -0.9 + 0.01 * (i % 7), 1.8 + 0.013 * (i % 5));
  }
  write_file(csv, text);
  REQUIRE(reasoner::import_csv(s, csv) == 40);
  auto before = snapshot(s);
  request_interrupt(SIGTERM);
  try {
    learner::learn(s);
    FAIL("not interrupted");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::Interrupted);
    CHECK(std::string(e.what()) == "interrupted by SIGTERM");
  }
  request_interrupt(0);
  CHECK(snapshot(s) == before);
  learner::learn(s);  // and without the request it runs
  CHECK(count(s, "SELECT count(*) FROM models") > 0);
}

TEST_CASE("an interrupt stops import-csv before its next row, and rolls the import back") {
  TempDir dir("interrupt_csv");
  auto s = db::Store::open(dir.file("kb.db"));
  std::string csv = dir.file("p.csv");
  std::string text = std::string(reasoner::kCsvHeader) + "\n";
  for (int i = 0; i < 5; ++i)
    text +=
        "KITCHEN,THOMAS,BREAKFAST,Cup,SinkArea,1,0.5,0,IslandArea,-0.9,1.8,1.57,right,"
        "rectangular_table\n";
  write_file(csv, text);
  auto before = snapshot(s);
  request_interrupt(SIGINT);
  try {
    reasoner::import_csv(s, csv);
    FAIL("not interrupted");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::Interrupted);
  }
  request_interrupt(0);
  CHECK(snapshot(s) == before);
  CHECK(reasoner::import_csv(s, csv) == 5);
}

TEST_CASE("SIGINT during demo: any long-running command says so and exits 130") {
  TempDir dir("interrupt_demo");
  const std::string store = dir.file("demo/demo.db");
  Child c({kPlacekbExe, "demo", "--dir", dir.file("demo")});
  // Its output is block-buffered in a pipe; the store appears when it starts to ingest.
  REQUIRE(c.read_until([&] { return std::filesystem::exists(store); }, 300));
  REQUIRE(c.running());
  c.signal(SIGINT);
  int rc = c.wait();
  INFO("stdout:\n" << c.out << "\nstderr:\n" << c.err);
  CHECK(rc == 130);
  CHECK(c.err.find("placekb demo: interrupted by SIGINT") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(store + "-wal"));
}
