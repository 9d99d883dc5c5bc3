// The CLI's data safety and rough edges (issue 15, SPEC §11), through the placekb program
// as a user runs it: --db against $PLACEKB_DB, named CSV imports, learn and demo refusing
// to delete unasked, `placekb remove`, the learn summary, validators with readable
// ranges, the resolved VR type of an alias, the surface frame in both orders, --json on
// `surface list`.
//
// PLACEKB_CLI overrides the program (default: BUILD/placekb), to run these against
// another build (tests/cli_support.h).
#include <fmt/format.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "db/placements.h"
#include "db/store.h"
#include "learner/model.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::test;
namespace fs = std::filesystem;

namespace {

int64_t count(const std::string& db, const std::string& sql) {
  db::OpenOptions oo;
  oo.read_only = true;
  auto s = db::Store::open(db, oo);
  auto q = s.prepare(sql);
  q.step();
  return q.int64(0);
}

const std::string kHeader =
    "kitchen_name,human_name,context,object-type,from-location,from-x,from-y,from-orient,"
    "to-location,to-x,to-y,to-orient,arm,table_name";

// n rows of type on a table at (x0, y0) in two seats, from a drawer; deterministic.
std::string rows(const std::string& type, int n, double x0, double y0,
                 const std::string& table_loc = "Table") {
  std::string out;
  for (int i = 0; i < n; ++i) {
    const double dx = 0.01 * (i % 5), dy = 0.013 * (i % 3), seat = i % 2 ? 0.6 : 0;
    out += fmt::format("K,H,C,{},Drawer,{},{},0.1,{},{},{},{},RIGHT,t\n", type, 2 + dx, 1 + dy,
                       table_loc, x0 + seat + dx, y0 + dy, 0.2 + 0.01 * i);
  }
  return out;
}

}  // namespace

TEST_CASE("--db beats $PLACEKB_DB, before or after the subcommand", "[cli]") {
  TempDir dir("cli_db");
  write_file(dir.path() / "p.csv", kHeader + "\n" + rows("Cup", 3, 0, 0));
  for (const char* form : {"--db flag.db import-csv p.csv", "import-csv p.csv --db flag.db",
                           "import-csv --db flag.db p.csv"}) {
    fs::remove(dir.path() / "env.db");
    fs::remove(dir.path() / "flag.db");
    auto r = cli(dir, form, "PLACEKB_DB=env.db");
    CHECK(r.rc == 0);
    CHECK(fs::exists(dir.path() / "flag.db"));
    CHECK_FALSE(fs::exists(dir.path() / "env.db"));
    CHECK(count(dir.file("flag.db"), "SELECT count(*) FROM placements") == 3);
  }
  // Without --db the environment decides, then ./placekb.db.
  auto r = cli(dir, "import-csv p.csv", "PLACEKB_DB=env.db");
  CHECK(r.rc == 0);
  CHECK(count(dir.file("env.db"), "SELECT count(*) FROM placements") == 3);
  r = cli(dir, "import-csv p.csv");
  CHECK(r.rc == 0);
  CHECK(fs::exists(dir.path() / "placekb.db"));
  // Reading commands too, and the nested ones (`surface list --db F`).
  r = cli(dir, "--db flag.db stats --json", "PLACEKB_DB=env.db");
  CHECK(r.rc == 0);
  r = cli(dir, "surface set K Table --x 0 --y 0 --sx 1 --sy 1 --db flag.db", "PLACEKB_DB=env.db");
  CHECK(r.rc == 0);
  r = cli(dir, "surface list --db flag.db", "PLACEKB_DB=env.db");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("K Table"));
  // Two different --db values are a usage error, not a silent choice.
  r = cli(dir, "--db a.db stats --db b.db");
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::Contains("--db given twice"));
}

TEST_CASE("import-csv: each import its own name, identical content a no-op", "[cli]") {
  TempDir dir("cli_import");
  write_file(dir.path() / "thesis_placements.csv", kHeader + "\n" + rows("Cup", 30, 0, 0));
  write_file(dir.path() / "sub/thesis_placements.csv", kHeader + "\n" + rows("Bowl", 10, 0, 0));
  write_file(dir.path() / "other.csv", kHeader + "\n" + rows("Bowl", 4, 1, 1));
  auto r = cli(dir, "--db s.db import-csv thesis_placements.csv");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("as import thesis_placements.csv"));
  // The issue's case: a smaller file of the same name replaced 357 rows by 10.
  r = cli(dir, "--db s.db import-csv sub/thesis_placements.csv");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("imported 10 placements") &&
                        Catch::Contains("as import thesis_placements-2.csv"));
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM placements") == 40);
  // The same content again: nothing imported, said so.
  r = cli(dir, "--db s.db import-csv sub/thesis_placements.csv");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out,
             Catch::Contains("nothing imported") && Catch::Contains("thesis_placements-2.csv"));
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM placements") == 40);
  // stats lists the imports by name.
  r = cli(dir, "--db s.db stats");
  CHECK_THAT(r.out, Catch::Contains("thesis_placements-2.csv  10 placements"));
  // --replace NAME replaces that import and says what it replaced.
  r = cli(dir, "--db s.db import-csv --replace thesis_placements-2.csv other.csv");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("replaced import thesis_placements-2.csv") &&
                        Catch::Contains("its 10 placements by 4 placements"));
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM placements") == 34);
  r = cli(dir, "--db s.db import-csv --replace nope.csv other.csv");
  CHECK(r.rc == 1);
  CHECK_THAT(r.err, Catch::Contains("no import named 'nope.csv'"));
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM placements") == 34);
}

TEST_CASE("learn removes models only with --replace and says which", "[cli]") {
  TempDir dir("cli_learn");
  write_file(dir.path() / "p.csv",
             kHeader + "\n" + rows("Cup", 12, 0, 0) + rows("BowlLarge", 14, 0, 0.3));
  REQUIRE(cli(dir, "--db s.db import-csv p.csv").rc == 0);
  auto r = cli(dir, "--db s.db learn");
  REQUIRE(r.rc == 0);
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM models") == 4);
  // The issue's case: --min-samples 100 deleted every model, unasked.
  r = cli(dir, "--db s.db learn --min-samples 100");
  CHECK(r.rc == 1);
  CHECK_THAT(r.err, Catch::Contains("would remove 4 models") &&
                        Catch::Contains("Cup destination (12 usable)") &&
                        Catch::Contains("BowlLarge storage (14 usable)") &&
                        Catch::Contains("--replace"));
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM models") == 4);
  r = cli(dir, "--db s.db learn --min-samples 13 --replace");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out,
             Catch::Contains("removed: K/H/C/t Cup destination (now 12 usable placements)") &&
                 Catch::Contains("removed: K/H/C/t Cup storage"));
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM models") == 2);
  // Refitting from new data is not a replacement: no --replace needed.
  write_file(dir.path() / "more.csv", kHeader + "\n" + rows("BowlLarge", 3, 0.1, 0.35));
  REQUIRE(cli(dir, "--db s.db import-csv more.csv").rc == 0);
  r = cli(dir, "--db s.db learn --min-samples 13");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("2 refit"));
}

TEST_CASE("learn says why it learned nothing: incomplete placements, too few samples", "[cli]") {
  TempDir dir("cli_summary");
  SECTION("too few samples and incomplete rows") {
    write_file(dir.path() / "p.csv", kHeader + "\n" + rows("Cup", 12, 0, 0) +
                                         rows("Spoon", 4, 0, 0) +
                                         "K,H,C,Cup,NIL,1,1,0,Table,1,1,0,RIGHT,t\n"
                                         "K,H,C,Cup,Drawer,NIL,1,0,Table,1,1,0,RIGHT,t\n");
    REQUIRE(cli(dir, "--db s.db import-csv p.csv").rc == 0);
    auto r = cli(dir, "--db s.db learn");
    CHECK(r.rc == 0);
    CHECK_THAT(r.out, Catch::Contains("placements: 16 complete, 2 incomplete") &&
                          Catch::Contains("1 without a pose, 1 without a surface") &&
                          Catch::Contains("fewer than 10 usable placements") &&
                          Catch::Contains("Spoon destination (4)"));
    r = cli(dir, "--db s.db learn --json");
    CHECK_THAT(r.out, Catch::Contains(R"("incomplete":2,"no_pose":1,"no_surface":1)") &&
                          Catch::Contains(R"("type":"Spoon","role":"storage","n":4)"));
  }
  SECTION("the real 2016 OWL logs: contacts only, no poses") {
    auto logs = shared_file("robcog");
    if (!logs) return;
    REQUIRE(cli(dir, fmt::format("--db s.db ingest '{}'", logs->string())).rc == 0);
    auto r = cli(dir, "--db s.db learn");
    CHECK(r.rc == 0);
    CHECK_THAT(r.out, Catch::Contains("0 refit, 0 reused") &&
                          Catch::Contains("placements: 0 complete, 9 incomplete") &&
                          Catch::Contains("9 without a pose") &&
                          Catch::Contains("no model was fitted: no placement is complete"));
  }
}

TEST_CASE("demo --dir refuses a directory it did not make and never deletes others' files",
          "[cli]") {
  TempDir dir("cli_demo");
  const fs::path notes = dir.path() / "demo2/episodes/mynotes.txt";
  write_file(notes, "my notes\n");
  auto r = cli(dir, "demo --dir demo2 --episodes 8");
  CHECK(r.rc == 1);
  CHECK_THAT(r.err,
             Catch::Contains("was not made by placekb demo") && Catch::Contains("--replace"));
  CHECK(slurp(notes) == "my notes\n");
  CHECK_FALSE(fs::exists(dir.path() / "demo2/demo.db"));
  // --replace writes the demo's files beside the user's; a rerun rewrites its own only.
  for (const char* args : {"demo --dir demo2 --episodes 8 --replace",
                           "demo --dir demo2 --episodes 8", "demo --dir demo2 --episodes 12"}) {
    r = cli(dir, args);
    CHECK(r.rc == 0);
    CHECK(slurp(notes) == "my notes\n");
    CHECK(fs::exists(dir.path() / "demo2/demo.db"));
    CHECK(fs::exists(dir.path() / "demo2/.placekb-demo"));
  }
  CHECK_THAT(r.out, Catch::Contains("files of the previous demo run"));
  // A new directory needs no flag.
  r = cli(dir, "demo --dir fresh --episodes 8");
  CHECK(r.rc == 0);
  CHECK(fs::exists(dir.path() / "fresh/.placekb-demo"));
  // A directory an earlier placekb demo made (no marker yet, only the demo's file names)
  // is rewritten without a flag; one more file of the user's and it is refused again.
  write_file(dir.path() / "old/demo.db", "");
  write_file(dir.path() / "old/episodes/RawData_x.json", "{}");
  r = cli(dir, "demo --dir old --episodes 8");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("holds only the files of an earlier demo"));
  CHECK(fs::exists(dir.path() / "old/episodes/RawData_x.json"));  // not deleted
  write_file(dir.path() / "old2/spoon_costmap.png", "");
  write_file(dir.path() / "old2/episodes/notes.md", "mine\n");
  r = cli(dir, "demo --dir old2 --episodes 8");
  CHECK(r.rc == 1);
  CHECK(slurp(dir.path() / "old2/episodes/notes.md") == "mine\n");
}

TEST_CASE("remove deletes an episode or an import on purpose and says what", "[cli]") {
  TempDir dir("cli_remove");
  const std::string ep = std::string(PLACEKB_SOURCE_DIR) + "/examples/episodes";
  write_file(dir.path() / "p.csv", kHeader + "\n" + rows("Cup", 12, 0, 0));
  REQUIRE(cli(dir, fmt::format("--db s.db ingest '{}'", ep)).rc == 0);
  REQUIRE(cli(dir, "--db s.db import-csv p.csv").rc == 0);
  REQUIRE(cli(dir, "--db s.db learn").rc == 0);
  const int64_t episodes = count(dir.file("s.db"), "SELECT count(*) FROM episodes");
  REQUIRE(episodes >= 1);
  const int64_t extracted =
      count(dir.file("s.db"),
            "SELECT count(*) FROM placements p JOIN episodes e ON e.id = p.episode_id "
            "WHERE e.name = 'breakfast_1'");
  REQUIRE(extracted > 0);

  auto r = cli(dir, "--db s.db remove --episode breakfast_1");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("removed episode breakfast_1:") &&
                        Catch::Contains(fmt::format("{} placements", extracted)) &&
                        Catch::Contains("`placekb learn` refits them"));
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM episodes") == episodes - 1);
  CHECK(count(dir.file("s.db"),
              "SELECT count(*) FROM placements WHERE episode_id IS NOT NULL AND episode_id NOT IN "
              "(SELECT id FROM episodes)") == 0);
  // Unknown names remove nothing, and say what there is.
  r = cli(dir, "--db s.db remove --import p.csv --episode nosuch");
  CHECK(r.rc == 1);
  CHECK_THAT(r.err, Catch::Contains("no episode named 'nosuch'"));
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM placements WHERE episode_id IS NULL") == 12);
  r = cli(dir, "--db s.db remove --import p.csv --json");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains(R"({"import":"p.csv","placements":12})"));
  CHECK(count(dir.file("s.db"), "SELECT count(*) FROM placements WHERE episode_id IS NULL") == 0);
  CHECK(cli(dir, "--db s.db remove").rc == 2);
}

// Issue 22 item 8: `remove --episode rob-muesli_1 nope` listed the stored episodes without
// rob-muesli_1 (the list was read after it was deleted, before the rollback) and cut the
// list at five. Now an unknown name removes nothing, the message says so and lists every
// stored name; a command whose names are all stored reports each removal.
TEST_CASE("remove with an unknown name removes nothing and lists every stored name", "[cli]") {
  TempDir dir("cli_remove_unknown");
  const std::string ep = std::string(PLACEKB_SOURCE_DIR) + "/examples/episodes";
  write_file(dir.path() / "p.csv", kHeader + "\n" + rows("Cup", 12, 0, 0));
  write_file(dir.path() / "q.csv", kHeader + "\n" + rows("Bowl", 12, 0, 0));
  REQUIRE(cli(dir, fmt::format("--db s.db ingest '{}'", ep)).rc == 0);
  REQUIRE(cli(dir, "--db s.db import-csv p.csv").rc == 0);
  REQUIRE(cli(dir, "--db s.db import-csv q.csv").rc == 0);
  const std::string episodes = "SELECT count(*) FROM episodes";
  const std::string placements = "SELECT count(*) FROM placements";
  REQUIRE(count(dir.file("s.db"), episodes) == 3);
  const int64_t all = count(dir.file("s.db"), placements);

  auto r = cli(dir, "--db s.db remove --episode breakfast_1 --episode nope");
  CHECK(r.rc == 1);
  CHECK(r.out.empty());
  CHECK_THAT(r.err,
             Catch::Contains("nothing was removed") && Catch::Contains("no episode named 'nope'") &&
                 Catch::Contains("the stored episodes: breakfast_1, breakfast_2, breakfast_3"));
  CHECK(count(dir.file("s.db"), episodes) == 3);
  CHECK(count(dir.file("s.db"), placements) == all);

  // Imports alike, and both kinds of unknown name in one message.
  r = cli(dir, "--db s.db remove --import p.csv --import nope.csv --episode gone");
  CHECK(r.rc == 1);
  CHECK_THAT(r.err, Catch::Contains("nothing was removed") &&
                        Catch::Contains("no episode named 'gone'") &&
                        Catch::Contains("no import named 'nope.csv'") &&
                        Catch::Contains("p.csv (12 placements), q.csv (12 placements)"));
  CHECK(count(dir.file("s.db"), placements) == all);

  // All names stored: each removal reported, a name given twice removed once.
  r = cli(dir, "--db s.db remove --episode breakfast_1 --episode breakfast_1 --import q.csv");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("removed episode breakfast_1:") &&
                        Catch::Contains("removed import q.csv: 12 placements"));
  CHECK(r.out.find("removed episode breakfast_1:") == r.out.rfind("removed episode breakfast_1:"));
  CHECK(count(dir.file("s.db"), episodes) == 2);
}

// Issue 22 item 7: `alias add mug NoSuchType` succeeded silently; only a later `costmap
// mug` failed. It still succeeds (the type may be learned later) but warns, naming the
// commands that list the known types; an alias to a stored type does not warn.
TEST_CASE("alias add to a type no store row has warns and says how to list the types", "[cli]") {
  TempDir dir("cli_alias_unknown");
  write_file(dir.path() / "p.csv", kHeader + "\n" + rows("Cup", 3, 0, 0));
  REQUIRE(cli(dir, "--db s.db import-csv p.csv").rc == 0);
  auto r = cli(dir, "--db s.db alias add mug NoSuchType");
  CHECK(r.rc == 0);
  CHECK(r.out == "mug -> NoSuchType\n");
  CHECK_THAT(r.err, Catch::Contains("warning") && Catch::Contains("'NoSuchType'") &&
                        Catch::Contains("learned later") &&
                        Catch::Contains("`placekb placements`") &&
                        Catch::Contains("`placekb stats`") && Catch::Contains("here: Cup"));
  CHECK(count(dir.file("s.db"),
              "SELECT count(*) FROM type_aliases WHERE alias = 'mug' AND type = 'NoSuchType'") ==
        1);
  r = cli(dir, "--db s.db alias add mug Cup");
  CHECK(r.rc == 0);
  CHECK(r.err.empty());
  // A new store has no types at all: the alias is made, and the warning says so.
  r = cli(dir, "--db new.db alias add mug Cup");
  CHECK(r.rc == 0);
  CHECK_THAT(r.err, Catch::Contains("warning") && Catch::Contains("none stored yet"));
}

TEST_CASE("numeric options: readable ranges, no wrap-around, no internal errors", "[cli]") {
  TempDir dir("cli_ranges");
  write_file(dir.path() / "p.csv", kHeader + "\n" + rows("Cup", 12, 0, 0));
  REQUIRE(cli(dir, "--db s.db import-csv p.csv").rc == 0);
  REQUIRE(cli(dir, "--db s.db learn").rc == 0);
  struct Case {
    const char* args;
    const char* says;
  };
  const Case cases[] = {
      {"learn --max-components 0", "--max-components: 0 is not an integer in 1..1000"},
      {"learn --min-samples -3", "--min-samples: -3 is not an integer in 1..2147483647"},
      {"learn --storage-components -1", "--storage-components: -1 is not an integer in 0..1000"},
      {"learn --seed -1", "--seed: -1 is not an integer in 0..18446744073709551615"},
      {"sample Cup -n -1", "-n: -1 is not an integer in 0..10000000"},
      {"sample Cup --seed 99999999999999999999999", "--seed: 99999999999999999999999 is not"},
      {"costmap Cup --resolution 0", "--resolution: 0 is not a finite number > 0"},
      {"costmap Cup --resolution nan", "--resolution: nan is not a finite number > 0"},
      {"costmap Cup --samples -2", "--samples: -2 is not an integer in 0..100000"},
      {"costmap Cup --placed Cup:nan,1", "X is 'nan', expected a finite number"},
      {"costmap Cup --placed Cup:0,1,inf", "YAW is 'inf', expected a finite number"},
      {"surface set K T --x 0 --y 0 --sx -1 --sy 1", "--sx: -1 is not a finite number > 0"},
      {"surface set K T --x inf --y 0 --sx 1 --sy 1", "--x: inf is not a finite number"},
      {"evaluate --runs -1", "--runs: -1 is not an integer in 0..1000000"},
      {"evaluate --max-components 0", "--max-components: 0 is not an integer in 1..1000"},
      {"demo --episodes 0", "--episodes: 0 is not an integer in 1..100000"},
      {"generate --out x --seed -5", "--seed: -5 is not an integer"},
      {"query true --limit -1", "--limit: -1 is not an integer in 0..2147483647"},
  };
  for (const auto& c : cases) {
    auto r = cli(dir, std::string("--db s.db ") + c.args);
    CHECK(r.rc == 2);
    CHECK_THAT(r.err, Catch::Contains(c.says));
    CHECK(r.err.size() < 400);  // no 300-digit bounds
    CHECK(r.err.find("internal error") == std::string::npos);
  }
  // In range works.
  auto r = cli(dir, "--db s.db sample Cup -n 0");
  CHECK(r.rc == 0);
}

TEST_CASE("locate, sample and costmap name the VR type an alias resolved to", "[cli]") {
  TempDir dir("cli_resolved");
  // cup stands for Cup, GlassRound and GlassTall; GlassRound has the most placements.
  write_file(dir.path() / "p.csv",
             kHeader + "\n" + rows("Cup", 11, 0, 0) + rows("GlassRound", 15, 0, 0.5));
  REQUIRE(cli(dir, "--db s.db import-csv p.csv").rc == 0);
  REQUIRE(cli(dir, "--db s.db learn").rc == 0);
  auto r = cli(dir, "--db s.db locate cup");
  CHECK(r.rc == 0);
  CHECK(r.out.substr(0, r.out.find('\n')) == "Table");
  CHECK_THAT(r.out,
             Catch::Contains("type: cup -> GlassRound (the one of Cup, GlassRound with the most "
                             "placements)"));
  r = cli(dir, "--db s.db locate cup --json");
  CHECK_THAT(r.out, Catch::Contains(R"("type":"GlassRound","requested":"cup")"));
  r = cli(dir, "--db s.db sample cup -n 2");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::StartsWith("# type: cup -> GlassRound"));
  r = cli(dir, "--db s.db sample cup -n 2 --json");
  CHECK_THAT(r.out, Catch::Contains(R"("type":"GlassRound","requested":"cup")") &&
                        Catch::Contains(R"("poses":[{"x":)"));
  r = cli(dir, "--db s.db costmap cup");
  CHECK_THAT(r.out, Catch::Contains("type: cup -> GlassRound"));
  r = cli(dir, "--db s.db costmap cup --json");
  CHECK_THAT(r.out,
             Catch::Contains(
                 R"("type":"GlassRound","requested":"cup","candidates":["Cup","GlassRound"])"));
  // A VR type resolves to itself.
  r = cli(dir, "--db s.db locate Cup --storage");
  CHECK_THAT(r.out, Catch::Contains("type: Cup\n"));
}

TEST_CASE("learn --frame surface: surface set before or after import-csv, storage in the map",
          "[cli]") {
  // The destination table at (1, 2) turned by 90 degrees; storage in a drawer.
  const std::string set = "surface set K Table --x 1 --y 2 --sx 1 --sy 2 --yaw 1.5707963267948966";
  const std::string csv = kHeader + "\n" + rows("Cup", 12, 0.8, 1.6) + rows("Bowl", 12, 1.1, 2.2);
  std::vector<learner::Model> models[2];
  for (int order = 0; order < 2; ++order) {
    TempDir dir("cli_frame");
    write_file(dir.path() / "p.csv", csv);
    if (order == 0) REQUIRE(cli(dir, "--db s.db " + set).rc == 0);
    REQUIRE(cli(dir, "--db s.db import-csv p.csv").rc == 0);
    if (order == 1) REQUIRE(cli(dir, "--db s.db " + set).rc == 0);
    auto r = cli(dir, "--db s.db learn --frame surface");
    CHECK(r.rc == 0);
    CHECK_THAT(r.out, Catch::Contains("4 refit"));
    db::OpenOptions oo;
    oo.read_only = true;
    auto s = db::Store::open(dir.file("s.db"), oo);
    models[order] = learner::load_models(s);
    REQUIRE(models[order].size() == 4);
    for (const auto& m : models[order]) {
      INFO(m.type << " " << learner::role_name(m.role));
      CHECK(m.frame == (m.role == learner::Role::Storage ? "map" : "surface"));
    }
    // The costmap comes back in the map frame where the table stands.
    r = cli(dir, "--db s.db costmap Cup --json");
    CHECK(r.rc == 0);
    // Switching back to the map frame refits the destinations only.
    r = cli(dir, "--db s.db learn");
    CHECK_THAT(r.out, Catch::Contains("2 refit, 2 reused"));
  }
  for (size_t i = 0; i < 4; ++i) {
    REQUIRE(models[0][i].components.size() == models[1][i].components.size());
    for (size_t c = 0; c < models[0][i].components.size(); ++c) {
      CHECK(models[0][i].components[c].mean.x() ==
            Approx(models[1][i].components[c].mean.x()).margin(1e-9));
      CHECK(models[0][i].components[c].mean.y() ==
            Approx(models[1][i].components[c].mean.y()).margin(1e-9));
    }
  }
  // A surface whose pose is unknown is named, not passed over in silence.
  TempDir dir("cli_frame_unknown");
  write_file(dir.path() / "p.csv", csv);
  REQUIRE(cli(dir, "--db s.db import-csv p.csv").rc == 0);
  auto r = cli(dir, "--db s.db learn --frame surface");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("left out: 24 destination placements on Table (kitchen K)") &&
                        Catch::Contains("placekb surface set K Table"));
}

TEST_CASE("every table-printing command takes --json: surface list", "[cli]") {
  TempDir dir("cli_json");
  REQUIRE(cli(dir, "--db s.db surface set K Table --x 1 --y 2 --sx 1 --sy 2").rc == 0);
  auto r = cli(dir, "--db s.db surface set K Table --x 1.5 --y 2 --sx 1 --sy 2");
  CHECK_THAT(r.out, Catch::Contains("replaced the earlier K Table: centre (1, 2, 0)"));
  r = cli(dir, "--db s.db surface list --json");
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::StartsWith("[\n{\"kitchen\":\"K\",\"name\":\"Table\",\"x\":1.5,"));
  for (const char* c :
       {"stats --json", "placements --json", "alias list --json", "learn --json", "poses --json"}) {
    r = cli(dir, std::string("--db s.db ") + c);
    CHECK(r.rc == 0);
    CHECK((r.out.front() == '{' || r.out.front() == '['));
  }
}
