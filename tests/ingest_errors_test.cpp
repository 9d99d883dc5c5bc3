// ingest: malformed inputs. Each case asserts that the one-line message names the file,
// the byte offset (JSON) or line (OWL) where it is known, and the problem; and that the
// store is exactly as it was (row counts and a hash of every table's rows).
#include <fmt/format.h>
#include <sys/wait.h>

#include <cstdio>

#include "ingest/ingest.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;

namespace {

const std::string kHead = R"({"format": "robcog-events/1", "episode": "bad", )";
const std::string kEntities =
    R"("entities": [{"id": "Cup_1", "class": "Cup"}, {"id": "Hand_1", "class": "RightHand", "kind": "hand"}])";

std::string log_with_events(const std::string& events) {
  return kHead + kEntities + R"(, "events": [)" + events + "]}";
}

const std::string kGoodLog = log_with_events(
    R"({"id": "G_1", "type": "GraspingSomething", "start": 1, "end": 2, "objectActedOn": "Cup_1"})");

std::string frame(double t, const std::string& x = "0.5") {
  return fmt::format(
      R"({{"timestamp": {}, "actors": [{{"name": "Cup_1", "pos": {{"x": {}, "y": 1, "z": 2}}, "rot": {{"w": 1, "x": 0, "y": 0, "z": 0}}}}]}})",
      t, x);
}

const char* kOwlHead = R"(<?xml version="1.0" encoding="utf-8"?>
<rdf:RDF xmlns:owl="http://www.w3.org/2002/07/owl#" xmlns:knowrob="http://knowrob.org/kb/knowrob.owl#" xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:knowrob_sim="http://knowrob.org/kb/knowrob_sim.owl#">
)";

struct Case {
  std::string name;
  std::vector<std::pair<std::string, std::string>> files;  // file name -> content
  std::string bad_file;                                    // the file the message must name
  std::string where;  // "byte N" or "line N" expected right after the file name, or ""
  std::string what;   // a fragment of the problem's description
  ingest::Options opts = {};
};

size_t nth(const std::string& s, const std::string& needle, int n = 1) {
  size_t p = std::string::npos;
  for (int i = 0; i < n; ++i) p = s.find(needle, p == std::string::npos ? 0 : p + 1);
  REQUIRE(p != std::string::npos);
  return p;
}

std::string byte(size_t off) {
  return fmt::format("byte {}", off);
}

std::vector<Case> cases() {
  std::vector<Case> cs;
  auto ev = [](const std::string& content) {
    return std::vector<std::pair<std::string, std::string>>{{"EventData_bad.json", content}};
  };
  // Syntax errors at simdjson's position for them, never "byte 0" (issue 15).
  {
    std::string c = kHead + kEntities + R"(, "events": [{"id": "G_1", "type": "Gr)";
    cs.push_back({"truncated JSON (inside a string)", ev(c), "EventData_bad.json",
                  byte(nth(c, "\"Gr")),
                  "invalid JSON: the string that starts here is never closed"});
  }
  {
    std::string c = kHead + R"("entities": [{"id": "Cup_1", "class": "Cup"}, )";
    cs.push_back({"truncated JSON (between two values)", ev(c), "EventData_bad.json",
                  byte(c.size()), "truncated JSON: the file ends inside an object or array"});
  }
  {
    std::string c = kHead + kEntities;  // no closing brace
    cs.push_back({"a missing closing brace", ev(c), "EventData_bad.json", byte(c.size()), "JSON"});
  }
  {
    std::string c = R"({"format": "robcog-events/1" "episode": "bad", "entities": []})";
    cs.push_back({"a missing comma", ev(c), "EventData_bad.json", byte(nth(c, "\"episode\"")),
                  "invalid JSON"});
  }
  {
    std::string c =
        "{\n  \"format\": \"robcog-events/1\",\n  \"episode\": \"bad,\n"
        "  \"entities\": []\n}\n";
    cs.push_back({"an unclosed string in a pretty-printed log", ev(c), "EventData_bad.json",
                  byte(nth(c, "\"bad")),
                  "the string that starts here is not closed before the "
                  "end of its line"});
  }
  {
    std::string c = kHead + "\"entities\": [{\"id\": \"Cup\t1\"}]}";
    cs.push_back({"a raw tab in a string", ev(c), "EventData_bad.json", byte(nth(c, "\t")),
                  "an unescaped control character (U+0009)"});
  }
  {
    std::string c = log_with_events(R"({"id": "G_1", "type": "T", "start": "abc", "end": 2})");
    cs.push_back({"a string where a number belongs", ev(c), "EventData_bad.json",
                  byte(nth(c, "\"abc\"")), "expected a number for \"start\", found a string"});
  }
  {
    std::string c = log_with_events(R"({"id": "G_1", "type": "T", "start": NaN, "end": 2})");
    cs.push_back({"NaN", ev(c), "EventData_bad.json", byte(nth(c, "NaN")),
                  "expected a number for \"start\""});
  }
  {
    std::string c = log_with_events(R"({"id": "G_1", "type": "T", "start": 1, "end": 1e999})");
    cs.push_back({"a number that overflows to Inf", ev(c), "EventData_bad.json",
                  byte(nth(c, "1e999")), "expected a number for \"end\""});
  }
  {
    std::string c = log_with_events(R"({"id": "G_1", "type": "T", "start": 5, "end": 3})");
    cs.push_back({"end before start", ev(c), "EventData_bad.json", byte(nth(c, "3}")),
                  "ends before it starts"});
  }
  {
    std::string c = log_with_events(
        R"({"id": "G_1", "type": "T", "start": 1, "end": 2, "objectActedOn": "Ghost_1"})");
    cs.push_back({"an event naming an undeclared entity", ev(c), "EventData_bad.json",
                  byte(nth(c, "\"Ghost_1\"")),
                  "'Ghost_1' as objectActedOn, which is not declared"});
  }
  {
    std::string c = log_with_events(
        R"({"id": "G_1", "type": "T", "start": 1, "end": 2, "inContact": ["Cup_1", "Nope_2"]})");
    cs.push_back({"an undeclared inContact partner", ev(c), "EventData_bad.json",
                  byte(nth(c, "\"Nope_2\"")), "'Nope_2' as inContact"});
  }
  {
    std::string c =
        kHead +
        R"("entities": [{"id": "Cup_1", "class": "Cup"}, {"id": "Cup_1", "class": "Cup"}]})";
    cs.push_back({"duplicate entity ids", ev(c), "EventData_bad.json", byte(nth(c, "\"Cup_1\"", 2)),
                  "duplicate id 'Cup_1'"});
  }
  {
    std::string c = log_with_events(R"({"id": "Cup_1", "type": "T", "start": 1, "end": 2})");
    cs.push_back({"an event id equal to an entity id", ev(c), "EventData_bad.json",
                  byte(nth(c, "\"Cup_1\"", 2)), "duplicate id 'Cup_1'"});
  }
  {
    std::string c =
        kHead + R"("entities": [{"id": "Caf)" + std::string("\xff\xfe") + R"(", "class": "Cup"}]})";
    cs.push_back(
        {"non-UTF-8 bytes", ev(c), "EventData_bad.json", byte(nth(c, "\xff")), "invalid UTF-8"});
  }
  cs.push_back({"an empty file", ev(""), "EventData_bad.json", "byte 0", "empty file"});
  {
    std::string c = R"([{"format": "robcog-events/1"}])";
    cs.push_back({"an array at the top level", ev(c), "EventData_bad.json", "byte 0",
                  "expected a JSON object at the top level"});
  }
  {
    std::string c = R"({"format": "robcog-events/2", "entities": []})";
    cs.push_back({"another format", ev(c), "EventData_bad.json",
                  byte(nth(c, "\"robcog-events/2\"")), "expected \"format\": \"robcog-events/1\""});
  }
  {
    std::string c =
        kHead + R"("entities": [{"id": "Cup_1", "class": "Cup", "kind": "furniture"}]})";
    cs.push_back({"an unknown kind", ev(c), "EventData_bad.json", byte(nth(c, "\"furniture\"")),
                  "expected one of object, surface, hand, camera, other"});
  }
  {
    std::string c = log_with_events(
        R"({"id": "G_1", "type": "T", "start": 1, "end": 2, "inContact": "Cup_1"})");
    cs.push_back({"inContact that is not an array", ev(c), "EventData_bad.json",
                  byte(nth(c, "\"Cup_1\"}")), "expected an array for \"inContact\""});
  }
  {
    std::string c = log_with_events(R"({"id": "G_1", "type": "T", "end": 2})");
    cs.push_back({"an event without start", ev(c), "EventData_bad.json", "byte",
                  "event 'G_1': expected a number for \"start\""});
  }
  {
    std::string c =
        kHead +
        R"("entities": [{"id": "Box_1", "pose": {"loc": {"x": 1, "y": 2}, "rot": {"x": 0, "y": 0, "z": 0, "w": 1}}}]})";
    cs.push_back({"a surface pose without z", ev(c), "EventData_bad.json", "byte",
                  "expected a number for \"pose.loc.z\""});
  }
  // ---- pose streams ----
  auto with_raw = [&](const std::string& raw) {
    return std::vector<std::pair<std::string, std::string>>{{"EventData_bad.json", kGoodLog},
                                                            {"RawData_bad.json", raw}};
  };
  {
    std::string r =
        frame(1) + "\n" + frame(2) + "\n" + frame(3, "\"oops\"") + "\n" + frame(4) + "\n";
    cs.push_back({"a RawData stream with one bad document in the middle", with_raw(r),
                  "RawData_bad.json", byte(nth(r, "\"oops\"")), "numbers x, y, z"});
  }
  {
    std::string r = frame(1) + "\n" + frame(2) + "\n" + frame(3, "{]") + "\n" + frame(4) + "\n";
    cs.push_back({"a RawData document with a syntax error in the middle", with_raw(r),
                  "RawData_bad.json", "byte", "expected"});
  }
  {
    std::string r = frame(1) + "\n" + frame(2) + "\n";
    std::string last = frame(3);
    r += last.substr(0, last.size() / 2);
    cs.push_back({"a truncated RawData stream", with_raw(r), "RawData_bad.json",
                  byte(nth(r, "{\"timestamp\": 3")), "truncated frame"});
  }
  {
    std::string r = frame(2) + frame(1);
    cs.push_back({"RawData timestamps going backwards", with_raw(r), "RawData_bad.json",
                  byte(nth(r, "{\"timestamp\": 1")), "earlier than its previous sample"});
  }
  {
    std::string r =
        frame(1) + "\n" +
        R"({"timestamp": 2, "actors": [{"name": "Cup_1", "pos": {"x": 1, "y": 1, "z": 1}}]})";
    cs.push_back({"an actor without rot", with_raw(r), "RawData_bad.json", "byte",
                  "\"rot\" for actor 'Cup_1'"});
  }
  {
    std::string r = frame(1) + "\n" + R"({"timestamp": 2, "actors": [{"name": "Cup_)" +
                    std::string("\xc3\x28") + R"(", "pos": {"x": 1, "y": 1, "z": 1}}]})";
    cs.push_back({"non-UTF-8 bytes in a RawData stream", with_raw(r), "RawData_bad.json",
                  byte(nth(r, "\xc3\x28")), "invalid UTF-8"});
  }
  {
    std::string r = frame(1) + "\n[1, 2, 3]\n";
    cs.push_back({"a RawData document that is not an object", with_raw(r), "RawData_bad.json",
                  byte(nth(r, "[1,")), "expected a JSON object"});
  }
  {
    std::string r = frame(1) + "\n" + R"({"actors": []})";
    cs.push_back({"a RawData frame without timestamp", with_raw(r), "RawData_bad.json", "byte",
                  "a number for \"timestamp\""});
  }
  {
    std::string big = R"({"timestamp": 1, "actors": [)";
    for (int i = 0; i < 40; ++i) {
      big += fmt::format(
          R"({}{{"name": "Cup_1", "pos": {{"x": {}, "y": 1, "z": 2}}, "rot": {{"w": 1, "x": 0, "y": 0, "z": 0}}}})",
          i ? "," : "", i);
    }
    big += "]}";
    std::string r = frame(0.5) + "\n" + big + "\n";
    Case c{"a RawData frame larger than the read window", with_raw(r), "RawData_bad.json",
           byte(nth(r, "{\"timestamp\": 1")), "no complete frame within 1024 bytes"};
    c.opts.rawdata_window = 1024;
    cs.push_back(c);
  }
  // ---- OWL ----
  auto owl = [](const std::string& content) {
    return std::vector<std::pair<std::string, std::string>>{{"EventData_bad.owl", content}};
  };
  cs.push_back({"OWL that is not XML", owl("this is { not xml\n"), "EventData_bad.owl", "line 1",
                "expected well-formed RDF/XML"});
  cs.push_back({"an empty OWL file", owl(""), "EventData_bad.owl", "line 1", "empty file"});
  {
    std::string c =
        std::string(kOwlHead) +
        R"(<owl:NamedIndividual rdf:about="http://knowrob.org/kb/unreal_log.owl#TouchingSituation_x">
<rdf:type rdf:resource="http://knowrob.org/kb/knowrob_sim.owl#TouchingSituation"/>
<knowrob:endTime rdf:resource="http://knowrob.org/kb/unreal_log.owl#timepoint_3.5"/>
</owl:NamedIndividual>
</rdf:RDF>
)";
    cs.push_back({"an OWL event without a startTime", owl(c), "EventData_bad.owl", "line",
                  "event 'TouchingSituation_x' has no knowrob:startTime"});
  }
  {
    std::string c =
        std::string(kOwlHead) +
        R"(<owl:NamedIndividual rdf:about="http://knowrob.org/kb/unreal_log.owl#GraspingSomething_x">
<rdf:type rdf:resource="http://knowrob.org/kb/knowrob.owl#GraspingSomething"/>
<knowrob:startTime rdf:resource="http://knowrob.org/kb/unreal_log.owl#timepoint_abc"/>
<knowrob:endTime rdf:resource="http://knowrob.org/kb/unreal_log.owl#timepoint_3.5"/>
</owl:NamedIndividual>
</rdf:RDF>
)";
    cs.push_back({"an OWL timepoint that is not a number", owl(c), "EventData_bad.owl", "line 5",
                  "expected log:timepoint_<seconds>"});
  }
  {
    std::string c =
        std::string(kOwlHead) +
        R"(<owl:NamedIndividual rdf:about="http://knowrob.org/kb/unreal_log.owl#GraspingSomething_x">
<rdf:type rdf:resource="http://knowrob.org/kb/knowrob.owl#GraspingSomething"/>
<knowrob:startTime rdf:resource="http://knowrob.org/kb/unreal_log.owl#timepoint_1.5"/>
)";
    cs.push_back(
        {"truncated OWL", owl(c), "EventData_bad.owl", "line", "expected well-formed RDF/XML"});
  }
  {
    std::string c =
        std::string(kOwlHead) +
        R"(<owl:NamedIndividual rdf:about="http://knowrob.org/kb/unreal_log.owl#GraspingSomething_x">
<rdf:type rdf:resource="http://knowrob.org/kb/knowrob.owl#GraspingSomething"/>
<knowrob:startTime rdf:resource="http://knowrob.org/kb/unreal_log.owl#timepoint_4"/>
<knowrob:endTime rdf:resource="http://knowrob.org/kb/unreal_log.owl#timepoint_3.5"/>
</owl:NamedIndividual>
</rdf:RDF>
)";
    cs.push_back({"an OWL event ending before it starts", owl(c), "EventData_bad.owl", "line",
                  "ends before it starts"});
  }
  return cs;
}

}  // namespace

TEST_CASE("malformed inputs: one-line messages naming file and place, store unchanged") {
  auto all = cases();
  REQUIRE(all.size() >= 15);
  for (const Case& c : all) {
    for (int jobs : {1, 2}) {
      DYNAMIC_SECTION(c.name << " (jobs " << jobs << ")") {
        TempDir dir("ingest_bad");
        // A store that already holds a good episode.
        write_file(dir.file("good/EventData_good.json"),
                   R"({"format": "robcog-events/1", "episode": "good", "entities": [{"id": "A_1"}],
                 "events": []})");
        auto store = db::Store::open(dir.file("kb.db"));
        ingest::ingest_paths(store, {dir.file("good")}, ingest::Options{});
        auto before = snapshot(store);
        for (const auto& [name, content] : c.files) write_file(dir.file("bad/" + name), content);
        ingest::Options o = c.opts;
        o.jobs = jobs;
        std::string msg;
        try {
          // The good episode again (unchanged) plus the bad one: nothing may change.
          ingest::ingest_paths(store, {dir.file("good"), dir.file("bad")}, o);
          FAIL("no error for " << c.name);
        } catch (const Error& e) {
          CHECK(e.kind() == Error::Kind::InvalidInput);
          msg = e.what();
        }
        INFO("message: " << msg);
        CHECK(msg.find('\n') == std::string::npos);
        std::string prefix = dir.file("bad/" + c.bad_file) + ": " + c.where;
        CHECK(msg.rfind(prefix, 0) == 0);
        CHECK(msg.find(c.what) != std::string::npos);
        CHECK(snapshot(store) == before);
      }
    }
  }
}

TEST_CASE("the CLI exits 1 on a bad file and leaves the database file's content unchanged") {
  std::string exe = std::string(PLACEKB_BUILD_DIR) + "/placekb";
  if (!std::filesystem::exists(exe)) {
    WARN("SKIPPED: " << exe << " is not built");
    return;
  }
  TempDir dir("ingest_cli");
  write_file(dir.file("in/EventData_ok.json"), kGoodLog);
  write_file(dir.file("bad/EventData_nope.json"),
             log_with_events(R"({"id": "G_1", "type": "T", "start": "abc", "end": 2})"));
  std::string db = dir.file("kb.db");
  auto run = [&](const std::string& args) {
    std::string cmd = fmt::format("'{}' ingest {} --db '{}' >'{}' 2>'{}'", exe, args, db,
                                  dir.file("out.txt"), dir.file("err.txt"));
    int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  REQUIRE(run("'" + dir.file("in") + "'") == 0);
  Snapshot before;
  {
    auto s = db::Store::open(db);
    before = snapshot(s);
  }
  CHECK(run("'" + dir.file("bad") + "'") == 1);
  std::ifstream err(dir.file("err.txt"));
  std::string line;
  std::getline(err, line);
  CHECK(line.find("EventData_nope.json: byte") != std::string::npos);
  auto s = db::Store::open(db);
  CHECK(snapshot(s) == before);
  // --keep-going: the good one lands, the bad one is listed, exit 1.
  std::filesystem::remove(db);
  CHECK(run("--keep-going '" + dir.file("in") + "' '" + dir.file("bad") + "'") == 1);
  auto s2 = db::Store::open(db);
  CHECK(count(s2, "SELECT count(*) FROM episodes") == 1);
  std::ifstream out(dir.file("out.txt"));
  std::string text((std::istreambuf_iterator<char>(out)), std::istreambuf_iterator<char>());
  CHECK(text.find("added bad") != std::string::npos);  // kGoodLog's episode is named "bad"
  CHECK(text.find("failed nope") != std::string::npos);
}

TEST_CASE("the CLI says so when a path holds no RobCoG log, and suggests import-csv for a CSV") {
  std::string exe = std::string(PLACEKB_BUILD_DIR) + "/placekb";
  TempDir dir("ingest_nothing");
  std::string db = dir.file("kb.db");
  auto run = [&](const std::string& path) {
    std::string cmd = fmt::format("'{}' ingest '{}' --db '{}' >'{}' 2>'{}'", exe, path, db,
                                  dir.file("out.txt"), dir.file("err.txt"));
    int rc = std::system(cmd.c_str());
    std::ifstream err(dir.file("err.txt"));
    std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
    return std::pair{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, text};
  };
  std::filesystem::create_directories(dir.file("empty"));
  {
    auto [rc, err] = run(dir.file("empty"));
    CHECK(rc == 1);
    CHECK(err == "placekb ingest: no RobCoG logs found in " + dir.file("empty") +
                     " (the directory is empty)\n");
  }
  std::string csv = dir.file("tables/placements.csv");
  write_file(csv, "kitchen_name,human_name\n");
  {
    auto [rc, err] = run(csv);
    CHECK(rc == 1);
    CHECK(err == "placekb ingest: no RobCoG logs found in " + csv +
                     ": it is a CSV file; placement CSVs are imported with `placekb import-csv " +
                     csv + "`\n");
  }
  write_file(dir.file("tables/notes.txt"), "hello");
  {
    auto [rc, err] = run(dir.file("tables"));
    CHECK(rc == 1);
    CHECK(err.find("no RobCoG logs found in " + dir.file("tables") + " (expected EventData_") !=
          std::string::npos);
    CHECK(err.find("its 1 CSV file(s) are imported with `placekb import-csv FILE`") !=
          std::string::npos);
  }
  // A path without logs beside one with a log: reported, and the log lands.
  write_file(dir.file("in/EventData_ok.json"), kGoodLog);
  {
    auto [rc, err] = run(dir.file("in") + "' '" + dir.file("empty"));
    CHECK(rc == 0);
    CHECK(err.find("no RobCoG logs found in " + dir.file("empty")) != std::string::npos);
  }
}
