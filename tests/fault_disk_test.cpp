// Fault test: a full disk. Through the API the store's connection gets a PRAGMA
// max_page_count just above its current size; through the CLI the child process gets a
// file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored so writes fail with EFBIG instead of
// killing it). Either way the ingest fails with a clear error, nothing of the failed call
// is in the store, the store passes integrity_check, and the next ingest (with room) works.
#include <fmt/format.h>
#include <sys/resource.h>

#include "ingest/ingest.h"
#include "tests/fault_support.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;

namespace {

struct Data {
  TempDir dir{"fault_disk"};
  std::string small, big;  // one small and one large generated episode, each its own dir
  std::map<std::string, EpisodeCounts> reference;
  Data() {
    std::string gen = dir.file("gen");
    REQUIRE(run({kPlacekbExe, "generate", "--out", gen, "--episodes", "4", "--seed", "5"},
                dir.file("gen.txt")) == 0);
    small = dir.file("small");
    big = dir.file("big");
    std::filesystem::create_directories(small);
    std::filesystem::create_directories(big);
    // The full_breakfast_setup episode is the large one (all the objects).
    for (const auto& e : std::filesystem::directory_iterator(gen)) {
      auto n = e.path().filename().string();
      bool is_big = n.find("full_breakfast_setup") != std::string::npos;
      bool is_small = n.find("rob-muesli") != std::string::npos;
      if (is_big) std::filesystem::copy(e.path(), big + "/" + n);
      if (is_small) std::filesystem::copy(e.path(), small + "/" + n);
    }
    REQUIRE(std::filesystem::file_size(std::filesystem::directory_iterator(big)->path()) > 0);
    auto ref = db::Store::open(":memory:");
    ingest::ingest_paths(ref, {small, big}, {});
    reference = episode_counts(ref);
    REQUIRE(reference.size() == 2);
  }
};

int64_t pragma(const db::Store& s, const std::string& sql) {
  auto q = s.prepare(sql);
  REQUIRE(q.step());
  return q.int64(0);
}

}  // namespace

TEST_CASE("full disk via max_page_count: clear error, nothing half-written, next ingest works") {
  Data d;
  std::string db = d.dir.file("kb.db");
  auto s = db::Store::open(db);
  ingest::ingest_paths(s, {d.small}, {});
  auto before = snapshot(s);
  int64_t pages = pragma(s, "PRAGMA page_count");
  pragma(s, fmt::format("PRAGMA max_page_count = {}", pages + 4));

  std::string msg;
  try {
    ingest::ingest_paths(s, {d.big}, {});
    FAIL("the ingest fitted into 4 more pages");
  } catch (const Error& e) {
    msg = e.what();
    CHECK(e.kind() == Error::Kind::Database);
  }
  INFO(msg);
  CHECK(msg.find("full") != std::string::npos);
  CHECK(snapshot(s) == before);
  CHECK(integrity(s) == "ok");
  CHECK(orphans(s) == 0);

  // Room again: the same ingest now lands whole.
  pragma(s, "PRAGMA max_page_count = 1073741823");
  ingest::ingest_paths(s, {d.big}, {});
  CHECK(episode_counts(s) == d.reference);
  CHECK(integrity(s) == "ok");
}

TEST_CASE("full disk via RLIMIT_FSIZE on the CLI: non-zero exit with the error, store intact") {
  Data d;
  std::string db = d.dir.file("kb.db");
  REQUIRE(run({kPlacekbExe, "ingest", d.small, "--db", db}, d.dir.file("a.txt")) == 0);
  Snapshot before;
  {
    auto s = db::Store::open(db);
    s.exec("PRAGMA wal_checkpoint(TRUNCATE)");
    before = snapshot(s);
  }
  auto limit = static_cast<rlim_t>(std::filesystem::file_size(db) + 64 * 1024);

  std::string out = d.dir.file("b.txt");
  pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    int fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    signal(SIGXFSZ, SIG_IGN);
    rlimit rl{limit, limit};
    setrlimit(RLIMIT_FSIZE, &rl);
    execl(kPlacekbExe.c_str(), kPlacekbExe.c_str(), "ingest", d.big.c_str(), "--db", db.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  int rc = wait_for(pid);
  std::string text = slurp(out);
  INFO("exit " << rc << ": " << text);
  CHECK(rc != 0);
  CHECK(rc < 128);  // an error exit, not a crash
  CHECK(text.find("placekb ingest:") != std::string::npos);
  bool names_cause = text.find("full") != std::string::npos ||
                     text.find("disk") != std::string::npos ||
                     text.find("I/O") != std::string::npos;
  CHECK(names_cause);

  {
    auto s = db::Store::open(db);
    CHECK(integrity(s) == "ok");
    CHECK(orphans(s) == 0);
    CHECK(snapshot(s) == before);
  }
  REQUIRE(run({kPlacekbExe, "ingest", d.big, "--db", db}, d.dir.file("c.txt")) == 0);
  auto s = db::Store::open(db, {.read_only = true});
  CHECK(without_placements(episode_counts(s)) == without_placements(d.reference));
}
