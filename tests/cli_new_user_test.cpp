// Issue 22, items 3, 4, 5, 10 and parts of 12, through the placekb program as a user runs
// it (tests/cli_support.h):
// - item 3: a placement outside its surface's stored extent (a unit slip) is refused by
//   import-csv, left out and named by learn (unless --include-outside), and learn says
//   when nothing could be checked;
// - item 4: an event log named alone pairs with the pose stream beside it, and naming
//   both files says no "no RobCoG logs found";
// - item 5: a file named like an event log that lacks what its format requires is
//   malformed input (never an empty episode, never an ontology);
// - item 10: --placed parses before or after the type;
// - item 12 (part): ontology list --json; no empty store left by a failed first write;
//   the non-finite yaw message; costmap --help names YAW; the missing-store message names
//   every command that creates a store.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_support.h"
#include "tests/test_support.h"

using namespace placekb::test;
namespace fs = std::filesystem;

namespace {

const char* kIsland = "surface set KITCHEN IslandArea --x -0.9175 --y 1.7925 --sx 0.805 --sy 2.455";

// The thesis CSV with the to-x of its CSV lines 5 and 9 written in millimetres (the
// issue's unit slip): returns the two slipped values.
std::vector<double> write_slipped_csv(const fs::path& from, const fs::path& to) {
  std::ifstream in(from);
  std::ofstream out(to);
  std::string line;
  std::vector<double> slipped;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n == 5 || n == 9) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
      REQUIRE(f.size() == 14);
      double mm = std::abs(std::stod(f[9])) * 1000;  // to-x, as the issue's 701.25
      slipped.push_back(mm);
      f[9] = fmt::format("{}", mm);
      line = fmt::format("{}", fmt::join(f, ","));
    }
    out << line << '\n';
  }
  return slipped;
}

// The means of the components `costmap TYPE --model thesis --json` prints.
std::vector<std::pair<double, double>> thesis_means(const TempDir& dir, const std::string& db,
                                                    const std::string& type) {
  Run r = cli(dir, fmt::format("--db {} costmap {} --model thesis --json", db, type));
  REQUIRE(r.rc == 0);
  std::vector<std::pair<double, double>> out;
  std::regex mean(R"re("mean":\[([-0-9.e+]+),([-0-9.e+]+)\])re");
  for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), mean);
       it != std::sregex_iterator(); ++it)
    out.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
  return out;
}

int count_of(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("issue 22 item 3: import-csv refuses placements outside the stored surface",
          "[cli][issue22]") {
  auto csv = shared_file("thesis_placements.csv");
  if (!csv) return;
  TempDir dir("new_user_outside");
  auto slipped = write_slipped_csv(*csv, dir.file("slip.csv"));
  REQUIRE(cli(dir, fmt::format("--db s.db {}", kIsland)).rc == 0);
  Run r = cli(dir, "--db s.db import-csv slip.csv");
  CHECK(r.rc == 1);
  CHECK(r.err.find("nothing imported") != std::string::npos);
  CHECK(r.err.find("slip.csv line 5: SpoonSoup destination") != std::string::npos);
  CHECK(r.err.find("slip.csv line 9: SpoonSoup destination") != std::string::npos);
  CHECK(r.err.find(fmt::format("({}, ", slipped[0])) != std::string::npos);
  CHECK(count_of(r.err, " line ") == 2);  // the two slipped rows, no other
  // Nothing of the file landed.
  Run p = cli(dir, "--db s.db placements --csv");
  CHECK(p.rc == 0);
  CHECK(count_of(p.out, "\n") <= 1);
  // The file as published imports beside the same surface: the check names only slips.
  CHECK(cli(dir, fmt::format("--db s.db import-csv '{}'", csv->string())).rc == 0);
}

TEST_CASE("issue 22 item 3: learn leaves stored outside placements out and names them",
          "[cli][issue22]") {
  auto csv = shared_file("thesis_placements.csv");
  if (!csv) return;
  TempDir dir("new_user_learn_outside");
  auto slipped = write_slipped_csv(*csv, dir.file("slip.csv"));
  // Imported before any surface is stored: accepted, and learn says nothing was checked.
  REQUIRE(cli(dir, "--db s.db import-csv slip.csv").rc == 0);
  Run unchecked = cli(dir, "--db s.db learn");
  REQUIRE(unchecked.rc == 0);
  CHECK(unchecked.out.find("not checked: no surface extent is stored") != std::string::npos);

  REQUIRE(cli(dir, fmt::format("--db s.db {}", kIsland)).rc == 0);
  Run l = cli(dir, "--db s.db learn");
  REQUIRE(l.rc == 0);
  CHECK(l.out.find("left out: 2 placement end(s) outside") != std::string::npos);
  CHECK(l.out.find("slip.csv line 5: SpoonSoup destination") != std::string::npos);
  CHECK(l.out.find("slip.csv line 9: SpoonSoup destination") != std::string::npos);
  CHECK(l.out.find("not checked") == std::string::npos);
  // Left out, no component of the thesis model reaches past the table (x < 0).
  for (auto [x, y] : thesis_means(dir, "s.db", "SpoonSoup")) CHECK(x < 0);
  Run j = cli(dir, "--db s.db learn --json");
  CHECK(j.out.find("\"outside_checked\":true") != std::string::npos);
  CHECK(count_of(j.out, "\"end\":\"destination\"") == 2);

  // Asked for, they are learned from: a component sits hundreds of metres away.
  Run inc = cli(dir, "--db s.db learn --include-outside");
  REQUIRE(inc.rc == 0);
  CHECK(inc.out.find("learned from (--include-outside) 2 placement end(s)") != std::string::npos);
  double far = 0;
  for (auto [x, y] : thesis_means(dir, "s.db", "SpoonSoup")) far = std::max(far, x);
  CHECK(far > 100);
  CHECK(far <= std::max(slipped[0], slipped[1]));
}

TEST_CASE("issue 22 item 4: an event log named alone takes the pose stream beside it",
          "[cli][issue22]") {
  TempDir dir("new_user_pairing");
  REQUIRE(cli(dir, "generate --out gen --episodes 2 --seed 4").rc == 0);
  Run whole = cli(dir, "--db dir.db ingest gen");
  REQUIRE(whole.rc == 0);
  std::smatch m;
  std::regex added(R"(added rob-muesli_1: \d+ entities, \d+ events, (\d+) pose samples)");
  REQUIRE(std::regex_search(whole.out, m, added));
  const std::string samples = m[1];
  CHECK(std::stoi(samples) > 0);

  Run alone = cli(dir, "--db one.db ingest gen/EventData_rob-muesli_1.json");
  CHECK(alone.rc == 0);
  REQUIRE(std::regex_search(alone.out, m, added));
  CHECK(m[1] == samples);
  CHECK(
      alone.out.find("paired gen/EventData_rob-muesli_1.json with gen/RawData_rob-muesli_1.json") !=
      std::string::npos);
  // The directory afterwards agrees with what the file brought in.
  Run later = cli(dir, "--db one.db ingest gen");
  CHECK(later.rc == 0);
  CHECK(later.out.find("unchanged rob-muesli_1") != std::string::npos);

  Run both =
      cli(dir, "--db both.db ingest gen/EventData_rob-muesli_1.json gen/RawData_rob-muesli_1.json");
  CHECK(both.rc == 0);
  CHECK(both.err.find("no RobCoG logs found") == std::string::npos);
  REQUIRE(std::regex_search(both.out, m, added));
  CHECK(m[1] == samples);
}

TEST_CASE("issue 22 item 5: a file named like an event log must be one", "[cli][issue22]") {
  TempDir dir("new_user_named");
  write_file(dir.path() / "logs" / "EventData_fake.json", "{\"name\":\"x\"}\n");
  Run r = cli(dir, "--db s.db ingest logs/EventData_fake.json");
  CHECK(r.rc == 1);
  CHECK(r.err.find("logs/EventData_fake.json") != std::string::npos);
  CHECK(r.err.find("no \"entities\" and no \"events\"") != std::string::npos);
  CHECK(r.out.find("added") == std::string::npos);
  CHECK_FALSE(fs::exists(dir.path() / "s.db"));  // and no store left behind (item 12)

  write_file(dir.path() / "logs" / "EventData_fake.json", "{\"entities\": [], \"name\": \"x\"}\n");
  r = cli(dir, "--db s.db ingest logs/EventData_fake.json");
  CHECK(r.rc == 1);
  CHECK(r.err.find("no \"events\"") != std::string::npos);

  // An OWL file of that name holding only classes is no ontology either.
  fs::remove(dir.path() / "logs" / "EventData_fake.json");
  write_file(dir.path() / "logs" / "u_9_EventData.owl",
             "<?xml version=\"1.0\"?>\n"
             "<rdf:RDF xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\"\n"
             "         xmlns:owl=\"http://www.w3.org/2002/07/owl#\">\n"
             "  <owl:Class rdf:about=\"http://example.org/x#Cup\"/>\n"
             "</rdf:RDF>\n");
  REQUIRE(cli(dir, "--db s.db alias add mug Cup").rc == 0);  // an existing store
  r = cli(dir, "--db s.db ingest logs");
  CHECK(r.rc == 1);
  CHECK(r.err.find("u_9_EventData.owl: no experiment individual") != std::string::npos);
  CHECK(r.out.find("ontology") == std::string::npos);
  Run o = cli(dir, "--db s.db ontology list --json");
  CHECK(o.rc == 0);
  CHECK(o.out == "[]\n");
  CHECK(fs::exists(dir.path() / "s.db"));  // a store that held something before stays
}

TEST_CASE("issue 22 item 10: --placed before or after the type", "[cli][issue22]") {
  auto csv = shared_file("thesis_placements.csv");
  if (!csv) return;
  TempDir dir("new_user_placed");
  REQUIRE(cli(dir, fmt::format("--db s.db import-csv '{}'", csv->string())).rc == 0);
  REQUIRE(cli(dir, "--db s.db learn").rc == 0);
  Run after = cli(dir, "--db s.db costmap SpoonSoup --placed BowlLarge:-0.75,1.06 --json");
  Run before = cli(dir, "--db s.db costmap --placed BowlLarge:-0.75,1.06 SpoonSoup --json");
  REQUIRE(after.rc == 0);
  CHECK(before.rc == 0);
  CHECK(before.out == after.out);
  CHECK(after.out.find("\"BowlLarge\"") != std::string::npos);
  Run s = cli(dir, "--db s.db sample --placed BowlLarge:-0.75,1.06 SpoonSoup -n 3 --seed 1");
  CHECK(s.rc == 0);

  // A yaw of inf is named as the yaw, and --help names the optional YAW.
  Run inf = cli(dir, "--db s.db costmap SpoonSoup --placed BowlLarge:-0.75,1.06,inf");
  CHECK(inf.rc != 0);
  CHECK(inf.err.find("YAW is 'inf', expected a finite number") != std::string::npos);
  Run nan = cli(dir, "--db s.db costmap SpoonSoup --placed BowlLarge:nan,1.06");
  CHECK(nan.rc != 0);
  CHECK(nan.err.find("X is 'nan'") != std::string::npos);
  Run help = cli(dir, "costmap --help");
  CHECK(help.out.find("TYPE:X,Y[,YAW]") != std::string::npos);
}

TEST_CASE("issue 22 item 12: a failed first write leaves no empty store", "[cli][issue22]") {
  TempDir dir("new_user_empty_store");
  write_file(dir.path() / "bad.csv", "not,a,placement,table\n1,2,3,4\n");
  Run r = cli(dir, "--db s.db import-csv bad.csv");
  CHECK(r.rc == 1);
  CHECK_FALSE(fs::exists(dir.path() / "s.db"));
  CHECK_FALSE(fs::exists(dir.path() / "s.db-wal"));
  CHECK_FALSE(fs::exists(dir.path() / "s.db-shm"));
  r = cli(dir, "--db s.db ingest nowhere");
  CHECK(r.rc == 1);
  CHECK_FALSE(fs::exists(dir.path() / "s.db"));
  // The same failure on a store that exists leaves it (and what it holds) alone.
  REQUIRE(cli(dir, "--db s.db alias add mug Cup").rc == 0);
  CHECK(cli(dir, "--db s.db import-csv bad.csv").rc == 1);
  Run a = cli(dir, "--db s.db alias list");
  CHECK(a.out.find("mug") != std::string::npos);
  // The missing-store message names every command that creates one.
  Run m = cli(dir, "--db other.db stats");
  CHECK(m.rc == 1);
  for (const char* c : {"ingest", "import-csv", "surface set", "footprint set|import", "alias add"})
    CHECK(m.err.find(c) != std::string::npos);
}

TEST_CASE("issue 22 item 12: ontology list --json", "[cli][issue22]") {
  auto owl = shared_file("knowrob/knowrob.owl");
  if (!owl) return;
  TempDir dir("new_user_ontology_json");
  REQUIRE(cli(dir, fmt::format("--db s.db ingest '{}'", owl->string())).rc == 0);
  Run text = cli(dir, "--db s.db ontology list");
  Run json = cli(dir, "--db s.db ontology list --json");
  REQUIRE(json.rc == 0);
  // The JSON row says what the text row says.
  std::smatch m;
  REQUIRE(std::regex_search(text.out, m,
                            std::regex(R"(knowrob.owl: (\d+) classes, (\d+) subclass edges)")));
  CHECK(json.out.find(fmt::format("\"name\":\"knowrob.owl\",\"classes\":{},\"subclass_edges\":{}",
                                  m[1].str(), m[2].str())) != std::string::npos);
  CHECK(json.out.starts_with("[{"));
  CHECK(json.out.ends_with("}]\n"));
}
