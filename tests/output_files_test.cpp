// Issue 22, items 1, 2, 9 and the --db part of 12, through the placekb program as a user
// runs it (tests/cli_support.h):
// - item 1: --png / --svg never overwrite the store or its journal (links included), nor a
//   file placekb did not draw unless --replace; pictures carry placekb's mark, and
//   overwriting one placekb drew is reported;
// - item 2: generate --out refuses a directory of the user's files, replaces (and says so)
//   the files of an earlier generate run only;
// - item 9: the demo shows the arrangement model's answer, the one its printed "same as"
//   commands give;
// - item 12 (part): demo and generate refuse --db instead of ignoring it.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_support.h"
#include "tests/test_support.h"

using namespace placekb::test;
namespace fs = std::filesystem;

namespace {

const std::string kPngMark = std::string("tEXtSoftware") + '\0' + "placekb";
const std::string kSqliteHeader = std::string("SQLite format 3") + '\0';

// A store with thesis and arrangement models, learned from generated episodes: s.db.
void learned_store(const TempDir& dir) {
  REQUIRE(cli(dir, "generate --out gen --episodes 12 --seed 3").rc == 0);
  REQUIRE(cli(dir, "--db s.db ingest gen").rc == 0);
  REQUIRE(cli(dir, "--db s.db learn").rc == 0);
}

bool is_store(const fs::path& p) {
  return slurp(p).starts_with(kSqliteHeader);
}

// The JSON files of dir (names), sorted.
std::vector<std::string> json_files(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("issue 22 item 1: pictures never overwrite the store or a file placekb did not draw",
          "[cli][issue22]") {
  TempDir dir("out_pictures");
  learned_store(dir);
  const fs::path store = dir.path() / "s.db";
  const std::string before = slurp(store);
  REQUIRE(before.starts_with(kSqliteHeader));

  // The store, by name, through a hard link and a symlink, and its journal files: refused,
  // --replace or not, for every command that draws.
  fs::create_hard_link(store, dir.path() / "hard.db");
  fs::create_symlink("s.db", dir.path() / "link.png");
  for (const char* args :
       {"--db s.db costmap spoon --png s.db", "--db s.db costmap spoon --svg s.db",
        "--db s.db costmap spoon --png hard.db", "--db s.db costmap spoon --png link.png",
        "--db s.db costmap spoon --png s.db-wal", "--db s.db costmap spoon --svg s.db-shm",
        "--db s.db costmap spoon --png s.db --replace", "--db link.png seats --png s.db",
        "--db s.db seats --png hard.db", "--db s.db seats --svg link.png --replace"}) {
    auto r = cli(dir, args);
    CHECK(r.rc == 1);
    CHECK_THAT(r.err, Catch::Contains("that is the store") && Catch::Contains("never"));
    CHECK(r.out.empty());  // refused before anything is computed
  }
  CHECK(slurp(store) == before);
  CHECK(cli(dir, "--db s.db stats").rc == 0);

  // New files: drawn with placekb's mark, nothing reported as replaced.
  auto r = cli(dir, "--db s.db costmap spoon --png c.png --svg c.svg");
  REQUIRE(r.rc == 0);
  CHECK(slurp(dir.path() / "c.png").starts_with("\x89PNG\r\n\x1a\n"));
  CHECK(slurp(dir.path() / "c.png").find(kPngMark) != std::string::npos);
  CHECK(slurp(dir.path() / "c.svg").find("<!-- placekb -->") != std::string::npos);
  CHECK(slurp(dir.path() / "c.svg").find("<svg") != std::string::npos);
  CHECK(r.err.find("replaced") == std::string::npos);
  r = cli(dir, "--db s.db seats --png seats.png --svg seats.svg");
  REQUIRE(r.rc == 0);
  CHECK(slurp(dir.path() / "seats.png").find(kPngMark) != std::string::npos);
  CHECK(slurp(dir.path() / "seats.svg").find("<!-- placekb -->") != std::string::npos);

  // placekb's own pictures are overwritten, and the command says so on stderr.
  r = cli(dir, "--db s.db costmap spoon --png c.png --svg c.svg");
  CHECK(r.rc == 0);
  CHECK_THAT(r.err, Catch::Contains("placekb costmap: replaced c.png (a picture placekb drew "
                                    "earlier)") &&
                        Catch::Contains("placekb costmap: replaced c.svg"));
  r = cli(dir, "--db s.db seats --png seats.png");
  CHECK(r.rc == 0);
  CHECK_THAT(r.err, Catch::Contains("placekb seats: replaced seats.png"));

  // Anything else is refused, naming the file and what is there, unless --replace.
  write_file(dir.path() / "notes.png", "my notes\n");
  write_file(dir.path() / "figure.svg", "<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>\n");
  fs::copy_file(store, dir.path() / "other.db");
  struct Case {
    std::string args, says;
  };
  const Case refused[] = {
      {"--db s.db costmap spoon --png notes.png", "--png notes.png: a text file of 9 bytes"},
      {"--db s.db costmap spoon --svg figure.svg", "an SVG image not drawn by placekb"},
      {"--db s.db seats --png other.db", "--png other.db: a SQLite database"},
      {"--db s.db costmap spoon --png gen", "--png gen: a directory is there"},
  };
  for (const auto& c : refused) {
    r = cli(dir, c.args);
    CHECK(r.rc == 1);
    CHECK_THAT(r.err, Catch::Contains(c.says));
    CHECK(r.out.empty());
  }
  CHECK(slurp(dir.path() / "notes.png") == "my notes\n");
  CHECK(slurp(dir.path() / "figure.svg").starts_with("<svg xmlns"));
  CHECK(is_store(dir.path() / "other.db"));
  r = cli(dir, "--db s.db costmap spoon --png notes.png --replace");
  CHECK(r.rc == 0);
  CHECK_THAT(r.err, Catch::Contains("replaced notes.png (a text file of 9 bytes), as --replace "
                                    "asked"));
  CHECK(slurp(dir.path() / "notes.png").find(kPngMark) != std::string::npos);
  // A directory stays refused with --replace; one file for two pictures is a usage error.
  CHECK(cli(dir, "--db s.db costmap spoon --png gen --replace").rc == 1);
  r = cli(dir, "--db s.db costmap spoon --png same --svg same");
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::Contains("--png and --svg name the same file same"));
  CHECK(slurp(store) == before);
}

TEST_CASE("issue 22 item 2: generate --out refuses the user's directory, replaces its own",
          "[cli][issue22]") {
  TempDir dir("out_generate");
  const std::string log = "{\"mine\": true}\n";
  write_file(dir.path() / "mylogs/EventData_rob-muesli_1.json", log);
  write_file(dir.path() / "mylogs/notes.txt", "my notes\n");
  auto r = cli(dir, "generate --out mylogs --episodes 4");
  CHECK(r.rc == 1);
  CHECK_THAT(r.err, Catch::Contains("--out mylogs was not made by placekb generate") &&
                        Catch::Contains("it holds 2 entries: EventData_rob-muesli_1.json, "
                                        "notes.txt") &&
                        Catch::Contains("--replace"));
  CHECK(slurp(dir.path() / "mylogs/EventData_rob-muesli_1.json") == log);
  CHECK(json_files(dir.path() / "mylogs").size() == 1);
  CHECK_FALSE(fs::exists(dir.path() / "mylogs/.placekb-generate"));

  // A new directory, then a rerun there: the earlier run's files are replaced, and said so.
  r = cli(dir, "generate --out gen --episodes 4");
  REQUIRE(r.rc == 0);
  CHECK(json_files(dir.path() / "gen").size() == 8);
  CHECK(fs::exists(dir.path() / "gen/.placekb-generate"));
  CHECK(r.err.find("removed") == std::string::npos);
  write_file(dir.path() / "gen/notes.txt", "mine\n");  // the user's file in it stays
  r = cli(dir, "generate --out gen --episodes 2");
  CHECK(r.rc == 0);
  CHECK_THAT(r.err, Catch::Contains("placekb generate: gen: removed the 8 files of the previous "
                                    "generate run"));
  CHECK(json_files(dir.path() / "gen").size() == 4);
  CHECK(slurp(dir.path() / "gen/notes.txt") == "mine\n");
  // Its marker is no log to ingest, and not reported as one.
  r = cli(dir, "--db g.db ingest gen");
  CHECK(r.rc == 0);
  CHECK(r.all().find(".placekb-generate") == std::string::npos);

  // --replace writes beside the user's files and names the ones it replaced.
  r = cli(dir, "generate --out mylogs --episodes 36 --replace");
  CHECK(r.rc == 0);
  CHECK_THAT(r.err, Catch::Contains("placekb generate: replacing 1 existing file in mylogs: "
                                    "EventData_rob-muesli_1.json"));
  CHECK(slurp(dir.path() / "mylogs/notes.txt") == "my notes\n");
  CHECK(slurp(dir.path() / "mylogs/EventData_rob-muesli_1.json") != log);
  // A file is not a directory to generate into.
  r = cli(dir, "generate --out mylogs/notes.txt --episodes 2");
  CHECK(r.rc == 1);
  CHECK_THAT(r.err, Catch::Contains("--out mylogs/notes.txt: a text file of 9 bytes is there, "
                                    "not a directory"));
  // An empty directory needs no flag.
  fs::create_directories(dir.path() / "empty");
  CHECK(cli(dir, "generate --out empty --episodes 2").rc == 0);
}

TEST_CASE("issue 22 item 9: the demo shows the answer its \"same as\" commands print",
          "[cli][issue22]") {
  TempDir dir("out_demo");
  auto demo = cli(dir, "demo --dir d");
  REQUIRE(demo.rc == 0);
  // "   (the same as: placekb --db d/demo.db costmap spoon --placed bowl:X,Y)", then the
  // answer as that command prints it, indented by three spaces.
  std::smatch m;
  REQUIRE(std::regex_search(demo.out, m,
                            std::regex(R"(\(the same as: placekb (--db \S+ costmap [^)]*)\)\n)")));
  const std::string costmap = m[1];
  CHECK(costmap.find("--model") == std::string::npos);  // the default model, as SPEC §8 says
  auto same = cli(dir, costmap);
  REQUIRE(same.rc == 0);
  CHECK_THAT(same.out, Catch::Contains("arrangement model"));
  std::string indented;
  std::istringstream lines(same.out);
  for (std::string l; std::getline(lines, l);) indented += "   " + l + "\n";
  CHECK_THAT(demo.out, Catch::Contains(m[0].str() + indented));
  // The sampled poses: those `placekb sample` prints for the same question.
  REQUIRE(std::regex_search(demo.out, m,
                            std::regex(R"(\(the same as: placekb (--db \S+ sample [^)]*)\):\n)")));
  auto sample = cli(dir, m[1].str());
  REQUIRE(sample.rc == 0);
  std::string poses;
  std::istringstream sampled(sample.out);
  for (std::string l; std::getline(sampled, l);)
    if (!l.starts_with("#")) poses += "   " + l + "\n";
  CHECK(std::count(poses.begin(), poses.end(), '\n') == 3);
  CHECK_THAT(demo.out, Catch::Contains(m[0].str() + poses));
  CHECK_THAT(sample.out, Catch::Contains("model arrangement"));
  // The picture is placekb's.
  CHECK(slurp(dir.path() / "d/spoon_costmap.png").find(kPngMark) != std::string::npos);
}

TEST_CASE("issue 22 item 12: demo and generate refuse --db rather than ignore it",
          "[cli][issue22]") {
  TempDir dir("out_nodb");
  struct Case {
    std::string args, says;
  };
  const Case cases[] = {
      {"--db x.db demo --dir d", "placekb demo: --db: demo uses no store"},
      {"demo --dir d --db x.db", "DIR/demo.db, in the directory that --dir names"},
      {"--db x.db generate --out g --episodes 2", "placekb generate: --db: generate uses no store"},
      {"generate --out g --episodes 2 --db x.db", "placekb --db FILE ingest DIR"},
  };
  for (const auto& c : cases) {
    auto r = cli(dir, c.args);
    CHECK(r.rc == 2);
    CHECK_THAT(r.err, Catch::Contains(c.says));
  }
  CHECK_FALSE(fs::exists(dir.path() / "x.db"));
  CHECK_FALSE(fs::exists(dir.path() / "d"));
  CHECK_FALSE(fs::exists(dir.path() / "g"));
  // $PLACEKB_DB, set for the other commands, is no error.
  auto r = cli(dir, "generate --out g --episodes 2", "PLACEKB_DB=x.db");
  CHECK(r.rc == 0);
  CHECK(json_files(dir.path() / "g").size() == 4);
  CHECK_FALSE(fs::exists(dir.path() / "x.db"));
}
