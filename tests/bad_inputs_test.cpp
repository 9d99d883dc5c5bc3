// The bad-input corpus, tests/data/bad/: every file (or directory, for pose streams that
// need their event log) is rejected with the message expected.txt gives, through the API
// and through the CLI (exit code 1), and the store it was ingested into is unchanged.
//
// expected.txt: one line per case, "NAME<TAB>SUBSTRING"; *.csv go through import_csv /
// `placekb import-csv`, everything else through ingest_paths / `placekb ingest`.
// tests/data/bad/known/ holds inputs that SHOULD be rejected but are not yet (reported,
// run as [!mayfail] so they show up without turning the suite red).
#include <fmt/format.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "ingest/ingest.h"
#include "reasoner/csv.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;

namespace {

const std::filesystem::path kBad = std::filesystem::path(PLACEKB_SOURCE_DIR) / "tests/data/bad";
const std::string kPlacekb = std::string(PLACEKB_BUILD_DIR) + "/placekb";

struct Case {
  std::string name, expect;
};

std::vector<Case> read_expected(const std::filesystem::path& file) {
  std::ifstream in(file);
  REQUIRE(in.good());
  std::vector<Case> cs;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    auto tab = line.find('\t');
    REQUIRE(tab != std::string::npos);
    cs.push_back({line.substr(0, tab), line.substr(tab + 1)});
  }
  return cs;
}

bool is_csv(const std::string& name) {
  return name.size() > 4 && name.compare(name.size() - 4, 4, ".csv") == 0;
}

// A store that already holds one good episode and one CSV import, so "unchanged" means
// something.
void seed(const std::string& db, const TempDir& dir) {
  auto s = db::Store::open(db);
  ingest::ingest_paths(
      s, {std::string(PLACEKB_SOURCE_DIR) + "/examples/episodes/EventData_breakfast_3.json"}, {});
  std::string csv = dir.file("seed.csv");
  write_file(csv, std::string(reasoner::kCsvHeader) +
                      "\nKITCHEN,THOMAS,BREAKFAST,Cup,SinkArea,1,0.5,0,IslandArea,-0.9,1.8,"
                      "1.57,right,rectangular_table\n");
  REQUIRE(reasoner::import_csv(s, csv) == 1);
}

// Runs the CLI on one case; returns {exit code, stderr+stdout}.
std::pair<int, std::string> run_cli(const Case& c, const std::string& db, const TempDir& dir) {
  std::string out = dir.file("cli.txt");
  std::string cmd =
      fmt::format("'{}' {} '{}' --db '{}' >'{}' 2>&1", kPlacekb,
                  is_csv(c.name) ? "import-csv" : "ingest", (kBad / c.name).string(), db, out);
  int st = std::system(cmd.c_str());
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, text.str()};
}

void check_case(const Case& c, const std::filesystem::path& base) {
  TempDir dir("bad");
  std::string db = dir.file("kb.db");
  seed(db, dir);
  auto s = db::Store::open(db);
  auto before = snapshot(s);
  std::string path = (base / c.name).string();
  REQUIRE(std::filesystem::exists(path));
  std::string msg;
  try {
    if (is_csv(c.name))
      reasoner::import_csv(s, path);
    else
      ingest::ingest_paths(s, {path}, {});
    FAIL("accepted");
  } catch (const Error& e) {
    msg = e.what();
    CHECK(e.kind() == Error::Kind::InvalidInput);
  }
  CHECK(msg.find(c.expect) != std::string::npos);
  CHECK(msg.find('\n') == std::string::npos);
  CHECK(snapshot(s) == before);

  auto [rc, text] = run_cli(c, db, dir);
  CHECK(rc == 1);
  CHECK(text.find(c.expect) != std::string::npos);
  CHECK(snapshot(s) == before);
}

}  // namespace

TEST_CASE("the bad-input corpus has at least 30 cases and every file is listed") {
  auto cs = read_expected(kBad / "expected.txt");
  CHECK(cs.size() >= 30);
  std::set<std::string> listed;
  for (const auto& c : cs) listed.insert(c.name);
  for (const auto& e : std::filesystem::directory_iterator(kBad)) {
    auto n = e.path().filename().string();
    if (n == "expected.txt" || n == "known") continue;
    CHECK(listed.count(n) == 1);
  }
}

TEST_CASE("every bad input is rejected with its message and leaves the store unchanged") {
  for (const auto& c : read_expected(kBad / "expected.txt")) {
    SECTION(c.name) {
      INFO(c.name << " expects: " << c.expect);
      check_case(c, kBad);
    }
  }
}

TEST_CASE("known gaps: inputs that should be rejected but are accepted", "[!mayfail]") {
  for (const auto& c : read_expected(kBad / "known/expected.txt")) {
    SECTION(c.name) {
      INFO(c.name << " expects: " << c.expect);
      check_case({"known/" + c.name, c.expect}, kBad);
    }
  }
}
