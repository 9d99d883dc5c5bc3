// How a store is opened (issue 15, items 6, 7 and 10; SPEC section 11):
// - no store is created by accident: every command but ingest, import-csv, surface set and
//   alias add refuses a missing file, naming it, and leaves no file behind;
// - a store this process may not write (a read-only file in a read-only directory, no -wal
//   or -shm) is read by the reading commands and by placekb_open(F, [read_only(true)])
//   with nothing written, tested as an unprivileged user (setpriv); the writing commands
//   fail naming the file, without SQL text;
// - a directory or a file that is no SQLite database gets a message that says so and
//   names it.
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "ingest/ingest.h"
#include "reasoner/csv.h"
#include "tests/fault_support.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;
namespace fs = std::filesystem;

namespace {

const std::string kExample =
    std::string(PLACEKB_SOURCE_DIR) + "/examples/episodes/EventData_breakfast_3.json";

struct Result {
  int rc;
  std::string out;  // stdout and stderr
};

Result cli(const TempDir& dir, std::vector<std::string> args) {
  args.insert(args.begin(), kPlacekbExe);
  const std::string out = dir.file("cli_out.txt");
  const int rc = run(args, out);
  return {rc, slurp(out)};
}

std::string one_line_csv(const TempDir& dir) {
  const std::string csv = dir.file("one.csv");
  write_file(csv, std::string(reasoner::kCsvHeader) +
                      "\nKITCHEN,THOMAS,BREAKFAST,Cup,SinkArea,1,0.5,0,IslandArea,-0.9,1.8,"
                      "1.57,RIGHT,rectangular_table\n");
  return csv;
}

// The store's own files: the file and any -wal, -shm or -journal beside it.
std::vector<std::string> store_files(const std::string& db) {
  std::vector<std::string> out;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    if (fs::exists(db + suffix)) out.push_back(db + suffix);
  return out;
}

bool leaks_sql(const std::string& text) {
  for (const char* sql : {"sqlite:", "PRAGMA", "INSERT", "BEGIN", "CREATE TABLE", "SELECT"})
    if (text.find(sql) != std::string::npos) return true;
  return false;
}

}  // namespace

// ---- no store created by accident (item 7) ------------------------------------------

TEST_CASE("commands that do not bring data in refuse a missing store and create none",
          "[cli][store]") {
  TempDir dir("store_missing");
  const std::string db = dir.file("mistyped.db");
  const std::vector<std::vector<std::string>> commands = {
      {"placements"},
      {"alias", "list"},
      {"alias", "remove", "cup"},
      {"surface", "list"},
      {"query", "ep_inst(E)"},
      {"learn"},
      {"stats"},
      {"costmap", "Cup"},
      {"locate", "Cup"},
      {"sample", "Cup"},
      {"evaluate"},
      {"poses"},
      {"schema"},
  };
  for (const auto& c : commands) {
    std::vector<std::string> args = c;
    args.insert(args.end(), {"--db", db});
    const Result r = cli(dir, args);
    INFO(fmt::format("placekb {}: exit {}: {}", fmt::join(c, " "), r.rc, r.out));
    CHECK(r.rc == 1);
    CHECK(r.out.find("'" + db + "' does not exist") != std::string::npos);
    CHECK(store_files(db).empty());
  }
}

TEST_CASE("ingest, import-csv, surface set and alias add create a missing store", "[cli][store]") {
  TempDir dir("store_create");
  const std::vector<std::vector<std::string>> commands = {
      {"ingest", kExample},
      {"import-csv", one_line_csv(dir)},
      {"surface", "set", "KITCHEN", "IslandArea", "--x", "-0.9", "--y", "1.8", "--sx", "0.8",
       "--sy", "2.4"},
      {"alias", "add", "mug", "Cup"},
  };
  int i = 0;
  for (const auto& c : commands) {
    const std::string db = dir.file(fmt::format("new{}.db", i++));
    std::vector<std::string> args = c;
    args.insert(args.end(), {"--db", db});
    const Result r = cli(dir, args);
    INFO(fmt::format("placekb {}: exit {}: {}", fmt::join(c, " "), r.rc, r.out));
    CHECK(r.rc == 0);
    CHECK(fs::exists(db));
    // ... and a reading command then reads it.
    CHECK(cli(dir, {"stats", "--db", db}).rc == 0);
  }
}

TEST_CASE("Store::open without create, or read-only, refuses a missing file", "[db][store]") {
  TempDir dir("store_missing_api");
  const std::string db = dir.file("none.db");
  for (const db::OpenOptions& o :
       {db::OpenOptions{.create = false}, db::OpenOptions{.read_only = true}}) {
    try {
      db::Store::open(db, o);
      FAIL("opened a missing store");
    } catch (const Error& e) {
      CHECK(e.kind() == Error::Kind::NotFound);
      CHECK(std::string(e.what()) == "store '" + db + "' does not exist");
    }
    CHECK(store_files(db).empty());
  }
  CHECK_THROWS_WITH(db::Store::open(dir.file("no/such/dir/x.db")),
                    Catch::Contains("no directory") && Catch::Contains("no/such/dir/x.db"));
}

// ---- what the messages say (item 10) ---------------------------------------------------

TEST_CASE("a directory or a file that is no database as store: the message says so and names it",
          "[cli][store]") {
  TempDir dir("store_bad_file");
  const std::string sub = dir.file("adir");
  fs::create_directories(sub);
  const std::string text = dir.file("notes.db");
  write_file(text, "these are my notes, not a database\n");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"stats"}, {"placements"}, {"learn"}, {"ingest", kExample}, {"import-csv", "x.csv"}}) {
    {
      std::vector<std::string> a = args;
      a.insert(a.end(), {"--db", sub});
      const Result r = cli(dir, a);
      INFO(fmt::format("placekb {} --db DIR: exit {}: {}", fmt::join(args, " "), r.rc, r.out));
      CHECK(r.rc == 1);
      CHECK(r.out.find("store '" + sub + "' is a directory") != std::string::npos);
      CHECK(r.out.find("disk I/O error") == std::string::npos);
    }
    {
      std::vector<std::string> a = args;
      a.insert(a.end(), {"--db", text});
      const Result r = cli(dir, a);
      INFO(fmt::format("placekb {} --db NOTES: exit {}: {}", fmt::join(args, " "), r.rc, r.out));
      CHECK(r.rc == 1);
      CHECK(r.out.find("'" + text + "' is not a placekb store: file is not a database") !=
            std::string::npos);
      CHECK(slurp(text) == "these are my notes, not a database\n");
    }
  }
  CHECK_THROWS_WITH(db::Store::open(sub), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(db::Store::open(text, {.read_only = true}),
                    Catch::Contains("'" + text + "' is not a placekb store"));
}

TEST_CASE("a read-only open writes nothing and names the file when it cannot read", "[db][store]") {
  TempDir dir("store_ro_api");
  const std::string db = dir.file("kb.db");
  {
    auto s = db::Store::open(db);
    ingest::ingest_paths(s, {kExample}, {});
  }
  REQUIRE(store_files(db) == std::vector<std::string>{db});
  const std::string before = slurp(db);
  {
    auto s = db::Store::open(db, {.read_only = true});
    CHECK(count(s, "SELECT count(*) FROM episodes") == 1);
    CHECK_THROWS_WITH(db::Transaction(s), Catch::Contains("cannot write store '" + db + "'"));
  }
  CHECK(slurp(db) == before);

  // A schema newer than this build's: named, not migrated.
  {
    sqlite3* raw = nullptr;
    REQUIRE(sqlite3_open(db.c_str(), &raw) == SQLITE_OK);
    REQUIRE(sqlite3_exec(raw, "PRAGMA user_version = 99", nullptr, nullptr, nullptr) == SQLITE_OK);
    sqlite3_close(raw);
  }
  CHECK_THROWS_WITH(db::Store::open(db, {.read_only = true}),
                    Catch::Contains("store '" + db + "' has schema version 99"));
  // An empty file (schema version 0) is not migrated by a read-only open.
  const std::string empty = dir.file("empty.db");
  write_file(empty, "");
  CHECK_THROWS_WITH(db::Store::open(empty, {.read_only = true}),
                    Catch::Contains("'" + empty + "' holds no placekb schema"));
  CHECK(fs::file_size(empty) == 0);
}

TEST_CASE("a write that the file refuses names the file, not the SQL", "[db][store]") {
  TempDir dir("store_write_error");
  const std::string db = dir.file("kb.db");
  auto s = db::Store::open(db);
  s.exec("PRAGMA query_only = 1");  // every write now fails with SQLITE_READONLY
  try {
    s.prepare("INSERT INTO type_aliases(alias, type) VALUES (?, ?)")
        .bind(1, "mug")
        .bind(2, "Cup")
        .run();
    FAIL("the write went through");
  } catch (const Error& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("cannot write store '") != std::string::npos);
    CHECK(what.find("kb.db': attempt to write a readonly database") != std::string::npos);
    CHECK_FALSE(leaks_sql(what));
  }
  try {
    s.exec("DELETE FROM type_aliases");
    FAIL("the write went through");
  } catch (const Error& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find("cannot write store '") != std::string::npos);
    CHECK_FALSE(leaks_sql(e.what()));
  }
}

// ---- a store this process may not write (item 6) ---------------------------------------

namespace {

// argv run as user and group 65534 (nobody), without supplementary groups.
std::vector<std::string> as_nobody(std::vector<std::string> argv, const std::string& home) {
  std::vector<std::string> out = {"/usr/bin/setpriv", "--reuid=65534", "--regid=65534",
                                  "--clear-groups",   "/usr/bin/env",  "HOME=" + home};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

std::string swipl_path() {
  const char* s = std::getenv("PLACEKB_SWIPL");
  return s ? s : "/usr/bin/swipl";
}

}  // namespace

TEST_CASE("an unprivileged user reads a store in a read-only directory, writing nothing",
          "[cli][store][prolog]") {
  if (geteuid() != 0) {
    fmt::print(stderr,
               "SKIPPED: the read-only store test runs as root (it makes the store "
               "root-owned and runs the commands as nobody through setpriv)\n");
    WARN("SKIPPED: not root");
    return;
  }
  if (!fs::exists("/usr/bin/setpriv")) {
    fmt::print(stderr, "SKIPPED: /usr/bin/setpriv (util-linux) is absent\n");
    WARN("SKIPPED: no setpriv");
    return;
  }
  TempDir dir("store_ro");
  // The programs, where nobody may run them (the checkout may be in a private directory).
  const fs::path bin = dir.path() / "bin";
  fs::create_directories(bin / "lib");
  fs::create_directories(bin / "prolog");
  fs::copy_file(kPlacekbExe, bin / "placekb");
  fs::copy_file(std::string(PLACEKB_BUILD_DIR) + "/lib/placekb4pl.so", bin / "lib/placekb4pl.so");
  fs::copy_file(std::string(PLACEKB_SOURCE_DIR) + "/prolog/placekb.pl", bin / "prolog/placekb.pl");
  const std::string placekb = (bin / "placekb").string();
  const std::string home = dir.file("home");
  fs::create_directories(home);
  fs::permissions(home, fs::perms::all);

  // A store with episodes, placements and models, made by root, then made read-only.
  const std::string gen = dir.file("gen");
  REQUIRE(cli(dir, {"generate", "--out", gen, "--episodes", "12", "--seed", "4"}).rc == 0);
  const std::string ro = dir.file("ro");
  fs::create_directories(ro);
  const std::string db = ro + "/kb.db";
  REQUIRE(cli(dir, {"ingest", gen, "--db", db}).rc == 0);
  REQUIRE(cli(dir, {"learn", "--db", db}).rc == 0);
  REQUIRE(store_files(db) == std::vector<std::string>{db});  // no -wal, no -shm
  fs::permissions(db, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                          fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const std::string before = slurp(db);
  struct stat st0 {};
  REQUIRE(::stat(db.c_str(), &st0) == 0);

  const std::string out = dir.file("nobody.txt");
  auto nobody = [&](const std::vector<std::string>& argv) {
    const int rc = run(as_nobody(argv, home), out);
    return Result{rc, slurp(out)};
  };
  // The user really cannot write there.
  REQUIRE(nobody({"/usr/bin/touch", ro + "/probe"}).rc != 0);

  SECTION("the reading commands work") {
    const std::vector<std::vector<std::string>> reads = {
        {"stats"},
        {"stats", "--json"},
        {"placements"},
        {"placements", "--csv"},
        {"costmap", "bowl", "--json"},
        {"locate", "bowl"},
        {"sample", "spoon", "-n", "3"},
        {"evaluate", "--runs", "1"},
        {"poses"},
        {"alias", "list"},
        {"surface", "list"},
    };
    for (const auto& c : reads) {
      std::vector<std::string> argv = {placekb};
      argv.insert(argv.end(), c.begin(), c.end());
      argv.insert(argv.end(), {"--db", db});
      const Result r = nobody(argv);
      INFO(fmt::format("nobody: placekb {}: exit {}: {}", fmt::join(c, " "), r.rc, r.out));
      CHECK(r.rc == 0);
      CHECK(r.out.find("readonly") == std::string::npos);
    }
    // A read-only file in a directory the user may write (as /tmp): read too, and no -wal
    // or -shm file of the user's appears beside it (the owner could not write it after).
    const std::string open_dir = dir.file("open");
    fs::create_directories(open_dir);
    fs::permissions(open_dir, fs::perms::all);
    const std::string db2 = open_dir + "/kb.db";
    fs::copy_file(db, db2);
    fs::permissions(db2, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
    for (const auto& c : std::vector<std::vector<std::string>>{{"stats"}, {"placements"}}) {
      std::vector<std::string> argv = {placekb};
      argv.insert(argv.end(), c.begin(), c.end());
      argv.insert(argv.end(), {"--db", db2});
      const Result r = nobody(argv);
      INFO(fmt::format("nobody: placekb {} (read-only file): exit {}: {}", fmt::join(c, " "), r.rc,
                       r.out));
      CHECK(r.rc == 0);
      CHECK(store_files(db2) == std::vector<std::string>{db2});
    }
    // placekb query falls back to a read-only open.
    const Result q = nobody({"/usr/bin/env", "PLACEKB_SOURCE_DIR=" + bin.string(),
                             "PLACEKB_BUILD_DIR=" + bin.string(), "PLACEKB_SWIPL=" + swipl_path(),
                             placekb, "query", "ep_inst(E)", "--limit", "1", "--db", db});
    INFO("nobody: placekb query: " << q.out);
    CHECK(q.rc == 0);
    CHECK(q.out.find("E = ") != std::string::npos);
  }

  SECTION("placekb_open(F, [read_only(true)]) in swipl") {
    const std::string goal = fmt::format(
        "placekb_open('{0}', [read_only(true)]),"
        " aggregate_all(count, ep_inst(_), N), format('episodes ~w~n', [N]),"
        " aggregate_all(count, placement(_, _, _, _, _, _), P), format('placements ~w~n', [P]),"
        " placement_costmap(bowl, [model(thesis), grid(false)], costmap(Cs, none)),"
        " length(Cs, K),"
        " format('components ~w~n', [K]),"
        " catch(placekb_ingest('{1}', []), E1, (print_message(error, E1), true)),"
        " placekb_close,"
        " catch(placekb_open('{0}'), E2, (print_message(error, E2), true))",
        db, gen);
    const Result r =
        nobody({swipl_path(), "-q", "--no-packs", "-p", "library=" + (bin / "prolog").string(),
                "-p", "foreign=" + (bin / "lib").string(), "-g", "use_module(library(placekb))",
                "-g", goal, "-t", "halt"});
    INFO("nobody: swipl: exit " << r.rc << ": " << r.out);
    CHECK(r.rc == 0);
    CHECK(r.out.find("episodes 12") != std::string::npos);
    CHECK(r.out.find("placements 0") == std::string::npos);
    CHECK(r.out.find("components 0") == std::string::npos);
    // The writes are refused, naming the predicate and the file.
    CHECK(r.out.find("placekb_ingest/2: cannot write store '" + db + "'") != std::string::npos);
    CHECK(r.out.find("placekb_open/2: cannot write store '" + db + "'") != std::string::npos);
    CHECK(r.out.find("Unknown") == std::string::npos);
  }

  SECTION("the writing commands fail, naming the file, without SQL") {
    const std::string csv = one_line_csv(dir);
    fs::permissions(csv, fs::perms::all);
    const std::vector<std::vector<std::string>> writes = {
        {"ingest", gen},
        {"learn"},
        {"import-csv", csv},
        {"alias", "add", "mug", "Cup"},
        {"surface", "set", "KITCHEN", "T", "--x", "0", "--y", "0", "--sx", "1", "--sy", "1"},
        {"schema"},
    };
    for (const auto& c : writes) {
      std::vector<std::string> argv = {placekb};
      argv.insert(argv.end(), c.begin(), c.end());
      argv.insert(argv.end(), {"--db", db});
      const Result r = nobody(argv);
      INFO(fmt::format("nobody: placekb {}: exit {}: {}", fmt::join(c, " "), r.rc, r.out));
      CHECK(r.rc == 1);
      CHECK(r.out.find("cannot write store '" + db + "': read-only") != std::string::npos);
      CHECK_FALSE(leaks_sql(r.out));
    }
  }

  // Nothing was written: no -wal or -shm appeared, the bytes and the mtime are the same.
  CHECK(store_files(db) == std::vector<std::string>{db});
  CHECK(slurp(db) == before);
  struct stat st1 {};
  REQUIRE(::stat(db.c_str(), &st1) == 0);
  CHECK(st1.st_mtim.tv_sec == st0.st_mtim.tv_sec);
  CHECK(st1.st_mtim.tv_nsec == st0.st_mtim.tv_nsec);
  fs::permissions(ro, fs::perms::owner_all);  // so that TempDir can remove it
}
