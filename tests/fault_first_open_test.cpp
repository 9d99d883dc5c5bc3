// Fault test (issue 15, item 5): concurrent first opens of a new store. Four `placekb
// ingest` processes start at once on a store that does not exist yet, 20 times over, each
// with its own episode: every process exits 0 and all four episodes land. Before, two of
// them raced to create the schema and one failed with "table episodes already exists"
// (3 of 5 tries). The same race in one process: threads opening a new store at once.
#include <fmt/format.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "tests/fault_support.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;

namespace {

constexpr int kProcesses = 4;
constexpr int kTries = 20;

// Four one-episode directories: the example episode under four names.
std::vector<std::string> episode_dirs(const TempDir& dir) {
  const std::string text =
      slurp(std::string(PLACEKB_SOURCE_DIR) + "/examples/episodes/EventData_breakfast_3.json");
  const std::string from = R"("episode": "breakfast_3")";
  REQUIRE(text.find(from) != std::string::npos);
  std::vector<std::string> dirs;
  for (int p = 0; p < kProcesses; ++p) {
    dirs.push_back(dir.file(fmt::format("ep{}", p)));
    std::filesystem::create_directories(dirs.back());
    std::string t = text;
    t.replace(t.find(from), from.size(), fmt::format(R"("episode": "first_open_{}")", p));
    write_file(dirs.back() + fmt::format("/EventData_first_open_{}.json", p), t);
  }
  return dirs;
}

}  // namespace

TEST_CASE("4 ingest processes on a new store, 20 times: all exit 0 and every episode lands",
          "[fault][concurrency]") {
  TempDir dir("first_open");
  const auto dirs = episode_dirs(dir);
  int failures = 0;
  for (int t = 0; t < kTries; ++t) {
    const std::string db = dir.file(fmt::format("try{}.db", t));
    std::vector<pid_t> pids;
    for (int p = 0; p < kProcesses; ++p)
      pids.push_back(spawn({kPlacekbExe, "ingest", dirs[p], "--db", db},
                           dir.file(fmt::format("out{}_{}.txt", t, p))));
    for (int p = 0; p < kProcesses; ++p) {
      const int rc = wait_for(pids[p]);
      const std::string text = slurp(dir.file(fmt::format("out{}_{}.txt", t, p)));
      INFO("try " << t << ", process " << p << ": exit " << rc << ": " << text);
      CHECK(rc == 0);
      CHECK(text.find("already exists") == std::string::npos);
      CHECK(text.find("locked") == std::string::npos);
      if (rc != 0) ++failures;
    }
    auto s = db::Store::open(db, {.read_only = true});
    const auto counts = episode_counts(s);
    INFO("try " << t);
    CHECK(counts.size() == kProcesses);
    for (int p = 0; p < kProcesses; ++p) CHECK(counts.count(fmt::format("first_open_{}", p)) == 1);
    CHECK(integrity(s) == "ok");
  }
  fmt::print("fault_first_open: {} processes x {} tries, {} failed\n", kProcesses, kTries,
             failures);
}

TEST_CASE("threads opening a new store at once all get the current schema", "[db][concurrency]") {
  TempDir dir("first_open_threads");
  constexpr int kThreads = 8;
  for (int t = 0; t < kTries; ++t) {
    const std::string db = dir.file(fmt::format("t{}.db", t));
    std::mutex m;
    std::condition_variable cv;
    int ready = 0;
    std::atomic<int> ok{0};
    std::vector<std::string> errors(kThreads);
    std::vector<std::thread> threads;
    for (int i = 0; i < kThreads; ++i) {
      threads.emplace_back([&, i] {
        {
          std::unique_lock lock(m);
          if (++ready == kThreads) cv.notify_all();
          cv.wait(lock, [&] { return ready == kThreads; });
        }
        try {
          auto s = db::Store::open(db);
          if (s.schema_version() == db::Store::current_schema_version()) ++ok;
        } catch (const std::exception& e) {
          errors[i] = e.what();
        }
      });
    }
    for (auto& th : threads) th.join();
    for (const auto& e : errors) {
      INFO("try " << t);
      CHECK(e.empty());
    }
    CHECK(ok == kThreads);
  }
}
