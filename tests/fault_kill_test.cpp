// Fault test: `placekb ingest` killed with SIGKILL at random moments, 50 times. After each
// kill the store passes PRAGMA integrity_check and holds only whole episodes: every
// episode present has exactly the rows a reference ingest of the same files gives, and no
// row belongs to a missing episode. Kills land on the same store until it is complete, so
// recovery of an interrupted store (hot WAL) is exercised too.
#include <fmt/format.h>

#include <chrono>
#include <random>
#include <thread>

#include "tests/fault_support.h"

using namespace placekb;
using namespace placekb::test;

TEST_CASE("kill -9 during ingest leaves only whole episodes") {
  TempDir dir("fault_kill");
  std::string data = dir.file("data");
  REQUIRE(run({kPlacekbExe, "generate", "--out", data, "--episodes", "4", "--seed", "11"},
              dir.file("gen.txt")) == 0);

  // The reference: one uninterrupted ingest.
  std::string ref_db = dir.file("ref.db");
  REQUIRE(run({kPlacekbExe, "ingest", data, "--db", ref_db}, dir.file("ref.txt")) == 0);
  auto reference = episode_counts(db::Store::open(ref_db, {.read_only = true}));
  REQUIRE(reference.size() == 4);

  std::mt19937 rng(20261212);
  std::uniform_int_distribution<int> delay_ms(0, 300);
  std::string db = dir.file("kb.db");
  int killed = 0, partial = 0, completed = 0;
  for (int i = 0; i < 50; ++i) {
    INFO("run " << i);
    pid_t pid = spawn({kPlacekbExe, "ingest", data, "--db", db}, dir.file("out.txt"));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    kill(pid, SIGKILL);
    int rc = wait_for(pid);
    if (rc == 128 + SIGKILL)
      ++killed;
    else
      CHECK(rc == 0);  // it finished before the kill: a clean run

    auto s = db::Store::open(db);
    auto got = check_whole_episodes(s, reference);  // an episode is there whole or not at all
    if (!got.empty() && got.size() < reference.size()) ++partial;
    if (got.size() == reference.size()) {  // complete: start over on a fresh store
      ++completed;
      s = db::Store();
      for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
    }
  }
  // A resumed ingest completes the store.
  REQUIRE(run({kPlacekbExe, "ingest", data, "--db", db}, dir.file("last.txt")) == 0);
  auto final_counts = episode_counts(db::Store::open(db, {.read_only = true}));
  REQUIRE(final_counts.size() == reference.size());
  for (const auto& [name, counts] : reference) CHECK(str(final_counts.at(name)) == str(counts));
  fmt::print(
      "fault_kill: {} of 50 runs killed, {} stores seen with some but not all episodes, "
      "{} completed\n",
      killed, partial, completed);
  CHECK(killed > 0);
}
