// ingest: JSON event logs, RawData pose streams (both forms, concatenated and one per
// line, across read windows), pairing, idempotency, --replace, --keep-going, --jobs.
// Some 550 lines because every case builds on the same small episodes written at the top;
// the error cases and OWL logs have their own files (ingest_errors_test, ingest_owl_test).
#include <fmt/format.h>

#include <cmath>
#include <map>
#include <set>

#include "db/poses.h"
#include "ingest/hash.h"
#include "ingest/ingest.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;
using ingest::EpisodeResult;

namespace {

// The SPEC §1.1 example, plus an event with taskContext.
const char* kEventLog = R"({
  "format": "robcog-events/1",
  "episode": "full_breakfast_setup_3",
  "kitchen": "KITCHEN", "human": "THOMAS", "context": "BREAKFAST", "table": "rectangular_table",
  "start": 0.0, "end": 312.7,
  "entities": [
    {"id": "Cup_80jZ", "class": "Cup", "kind": "object"},
    {"id": "IslandArea_a1B2", "class": "IslandArea", "kind": "surface",
     "pose": {"loc": {"x": -0.9, "y": 1.8, "z": 0.85}, "rot": {"x": 0, "y": 0, "z": 0.5, "w": 0.8660254}},
     "size": {"x": 0.80, "y": 2.45, "z": 0.05}},
    {"id": "SinkDrawerLeftMiddle_jqU4", "class": "SinkDrawerLeftMiddle", "kind": "surface"},
    {"id": "RightHand_tFgE", "class": "RightHand", "kind": "hand"},
    {"id": "LeftHand_Q1wE", "class": "LeftHand", "kind": "hand"},
    {"id": "Spoon_noKind"}
  ],
  "events": [
    {"id": "GraspingSomething_itfB", "type": "GraspingSomething", "start": 7.09, "end": 20.29,
     "objectActedOn": "Cup_80jZ", "performedBy": "RightHand_tFgE"},
    {"id": "PlacingSomething_x1Qa", "type": "PlacingSomething", "start": 19.80, "end": 20.29,
     "objectActedOn": "Cup_80jZ", "performedBy": "RightHand_tFgE"},
    {"id": "TouchingSituation_zqwI", "type": "TouchingSituation", "start": 0.41, "end": 7.10,
     "inContact": ["SinkDrawerLeftMiddle_jqU4", "Cup_80jZ"], "taskContext": "Contact-Sink-Cup"},
    {"id": "SupportedBySituation_k2Lm", "type": "SupportedBySituation", "start": 0.0, "end": 7.09,
     "isSupported": "Cup_80jZ", "isSupporting": "SinkDrawerLeftMiddle_jqU4"},
    {"id": "OpeningDrawer_9PzX", "type": "OpeningDrawer", "start": 3.0, "end": 4.1,
     "objectActedOn": "SinkDrawerLeftMiddle_jqU4", "performedBy": "LeftHand_Q1wE",
     "someOtherKey": {"ignored": [1, 2, 3]}}
  ]
})";

// A minimal event log declaring the actors the pose streams below use.
std::string small_log(const std::string& episode, const std::string& extra_entity = "") {
  return fmt::format(R"({{"format": "robcog-events/1", "episode": "{}",
  "entities": [{{"id": "Cup_80jZ", "class": "Cup"}}, {{"id": "RightHand_tFgE", "class": "RightHand", "kind": "hand"}}{}],
  "events": [{{"id": "GraspingSomething_a", "type": "GraspingSomething", "start": 1.0, "end": 2.5,
              "objectActedOn": "Cup_80jZ", "performedBy": "RightHand_tFgE"}}]}})",
                     episode, extra_entity);
}

struct Sample {
  std::string actor;
  db::PoseSample s;
};

// Frames: the cup moves every frame, the hand every 2nd, an undeclared spoon every 3rd
// and an undeclared actor with a non-ASCII id every 5th. Values are exact in decimal.
std::vector<std::vector<Sample>> make_frames(int n) {
  std::vector<std::vector<Sample>> frames;
  for (int k = 0; k < n; ++k) {
    double t = 1.0 + 0.125 * k;
    std::vector<Sample> f;
    auto add = [&](const std::string& a, double off) {
      f.push_back({a, {t, off + 0.5 * k, -0.25 * k, 0.75, 0.0, 0.0, std::sin(0.001 * k), 1.0}});
    };
    add("Cup_80jZ", 0);
    if (k % 2 == 0) add("RightHand_tFgE", 10);
    if (k % 3 == 0) add("SpoonSoup_x9", 20);
    if (k % 5 == 0)
      add("T\xc3\xa4sse_\xc3\xbc"
          "1",
          30);
    frames.push_back(std::move(f));
  }
  return frames;
}

enum class Form { Legacy, Newer };

std::string frame_json(double t, const std::vector<Sample>& f, Form form) {
  std::string out = fmt::format("{{\"timestamp\": {}, \"{}\": [", t,
                                form == Form::Legacy ? "actors" : "entities");
  for (size_t i = 0; i < f.size(); ++i) {
    const auto& s = f[i].s;
    if (i) out += ", ";
    if (form == Form::Legacy) {
      out += fmt::format(
          "{{\"name\": \"{}\", \"pos\": {{\"x\": {}, \"y\": {}, \"z\": {}}}, \"rot\": {{\"w\": {}, "
          "\"x\": {}, \"y\": {}, \"z\": {}}}, \"bones\": [{{\"name\": \"b\", \"pos\": {{\"x\": 1, "
          "\"y\": 2, \"z\": 3}}}}]}}",
          f[i].actor, s.x, s.y, s.z, s.qw, s.qx, s.qy, s.qz);
    } else {
      out += fmt::format(
          "{{\"id\": \"{}\", \"class\": \"Whatever\", \"loc\": {{\"x\": {}, \"y\": {}, \"z\": "
          "{}}}, "
          "\"rot\": {{\"x\": {}, \"y\": {}, \"z\": {}, \"w\": {}}}}}",
          f[i].actor, s.x, s.y, s.z, s.qx, s.qy, s.qz, s.qw);
    }
  }
  return out + "]}";
}

std::string stream_json(const std::vector<std::vector<Sample>>& frames, Form form,
                        const char* sep) {
  std::string out;
  for (const auto& f : frames) {
    out += frame_json(f.front().s.t, f, form);
    out += sep;
  }
  return out;
}

// The samples the store holds, per actor, decoded from the chunks.
std::map<std::string, std::vector<db::PoseSample>> stored_samples(const db::Store& s,
                                                                  const std::string& episode) {
  std::map<std::string, std::vector<db::PoseSample>> out;
  auto q = s.prepare(
      "SELECT en.name, c.data FROM pose_chunks c JOIN entities en ON en.pk = c.entity_pk "
      "JOIN episodes ep ON ep.id = en.episode_id WHERE ep.name = ? ORDER BY en.pk, c.t_first");
  q.bind(1, episode);
  while (q.step()) {
    auto& v = out[q.text(0)];
    for (const auto& x : db::decode_chunk(q.blob(1))) v.push_back(x);
  }
  return out;
}

std::map<std::string, std::vector<db::PoseSample>> expected_samples(
    const std::vector<std::vector<Sample>>& frames) {
  std::map<std::string, std::vector<db::PoseSample>> out;
  for (const auto& f : frames) {
    for (const auto& s : f) out[s.actor].push_back(s.s);
  }
  return out;
}

void check_same(const std::map<std::string, std::vector<db::PoseSample>>& got,
                const std::map<std::string, std::vector<db::PoseSample>>& want) {
  REQUIRE(got.size() == want.size());
  for (const auto& [actor, w] : want) {
    INFO("actor " << actor);
    REQUIRE(got.count(actor) == 1);
    const auto& g = got.at(actor);
    REQUIRE(g.size() == w.size());
    for (size_t i = 0; i < w.size(); ++i) {
      INFO("sample " << i);
      REQUIRE(g[i].t == w[i].t);
      REQUIRE(g[i].x == w[i].x);
      REQUIRE(g[i].y == w[i].y);
      REQUIRE(g[i].z == w[i].z);
      REQUIRE(g[i].qx == w[i].qx);
      REQUIRE(g[i].qy == w[i].qy);
      REQUIRE(g[i].qz == w[i].qz);
      REQUIRE(g[i].qw == w[i].qw);
    }
  }
}

ingest::Options opts_default() {
  return ingest::Options{};
}

}  // namespace

TEST_CASE("content hashes are XXH64 (reference vectors)") {
  CHECK(ingest::hash_bytes("", 0) == 0xEF46DB3751D8E999ULL);
  CHECK(ingest::hash_bytes("abc", 3) == 0x44BC2CF5AD770999ULL);
  // Incremental updates in odd pieces give the one-shot hash.
  std::string text;
  for (int i = 0; i < 1000; ++i) text += fmt::format("{},", i * 7919);
  ingest::Hasher h;
  for (size_t i = 0; i < text.size();) {
    size_t n = std::min<size_t>(1 + i % 37, text.size() - i);
    h.update(text.data() + i, n);
    i += n;
  }
  CHECK(h.digest() == ingest::hash_bytes(text.data(), text.size()));
}

TEST_CASE("a JSON event log becomes episode, entity, event and participant rows") {
  TempDir dir("ingest_json");
  write_file(dir.file("EventData_ep3.json"), kEventLog);
  auto store = db::Store::open(dir.file("kb.db"));
  auto rep = ingest::ingest_paths(store, {dir.path().string()}, opts_default());
  REQUIRE(rep.episodes.size() == 1);
  CHECK(rep.episodes[0].status == EpisodeResult::Status::Added);
  CHECK(rep.episodes[0].name == "full_breakfast_setup_3");
  CHECK(rep.episodes[0].entities == 6);
  CHECK(rep.episodes[0].events == 5);

  auto ep = store.prepare(
      "SELECT name, kitchen, human, context, table_name, start_time, end_time, source_files "
      "FROM episodes");
  REQUIRE(ep.step());
  CHECK(ep.text(0) == "full_breakfast_setup_3");
  CHECK(ep.text(1) == "KITCHEN");
  CHECK(ep.text(2) == "THOMAS");
  CHECK(ep.text(3) == "BREAKFAST");
  CHECK(ep.text(4) == "rectangular_table");
  CHECK(ep.real(5) == 0.0);
  CHECK(ep.real(6) == 312.7);
  CHECK(ep.text(7).find("EventData_ep3.json") != std::string::npos);

  std::map<std::string, std::pair<std::string, std::string>> ents;
  auto en = store.prepare("SELECT name, class, kind FROM entities");
  while (en.step()) ents[en.text(0)] = {en.text(1), en.text(2)};
  std::map<std::string, std::pair<std::string, std::string>> want_ents = {
      {"Cup_80jZ", {"Cup", "object"}},
      {"IslandArea_a1B2", {"IslandArea", "surface"}},
      {"SinkDrawerLeftMiddle_jqU4", {"SinkDrawerLeftMiddle", "surface"}},
      {"RightHand_tFgE", {"RightHand", "hand"}},
      {"LeftHand_Q1wE", {"LeftHand", "hand"}},
      {"Spoon_noKind", {"Spoon", "object"}},  // no class: id prefix; no kind: object
  };
  CHECK(ents == want_ents);

  auto pose = store.prepare(
      "SELECT x, y, z, qx, qy, qz, qw, sx, sy, sz FROM entities WHERE name = 'IslandArea_a1B2'");
  REQUIRE(pose.step());
  std::vector<double> want_pose = {-0.9, 1.8, 0.85, 0, 0, 0.5, 0.8660254, 0.80, 2.45, 0.05};
  for (int i = 0; i < 10; ++i) CHECK(pose.real(i) == want_pose[i]);
  CHECK(count(store, "SELECT count(*) FROM entities WHERE x IS NOT NULL") == 1);
  auto surf = store.prepare("SELECT kitchen, name, x, qz, qw, sy FROM surfaces");
  REQUIRE(surf.step());
  CHECK(surf.text(0) == "KITCHEN");
  CHECK(surf.text(1) == "IslandArea_a1B2");
  CHECK(surf.real(2) == -0.9);
  CHECK(surf.real(3) == 0.5);
  CHECK(surf.real(4) == 0.8660254);
  CHECK(surf.real(5) == 2.45);
  CHECK_FALSE(surf.step());

  struct Ev {
    std::string type;
    double start, end;
    std::optional<std::string> ctx;
    bool operator==(const Ev& o) const {
      return type == o.type && start == o.start && end == o.end && ctx == o.ctx;
    }
  };
  std::map<std::string, Ev> evs;
  auto ev = store.prepare("SELECT name, type, start_time, end_time, task_context FROM events");
  while (ev.step()) evs[ev.text(0)] = {ev.text(1), ev.real(2), ev.real(3), ev.opt_text(4)};
  std::map<std::string, Ev> want_evs = {
      {"GraspingSomething_itfB", {"GraspingSomething", 7.09, 20.29, {}}},
      {"PlacingSomething_x1Qa", {"PlacingSomething", 19.80, 20.29, {}}},
      {"TouchingSituation_zqwI", {"TouchingSituation", 0.41, 7.10, "Contact-Sink-Cup"}},
      {"SupportedBySituation_k2Lm", {"SupportedBySituation", 0.0, 7.09, {}}},
      {"OpeningDrawer_9PzX", {"OpeningDrawer", 3.0, 4.1, {}}},
  };
  CHECK(evs == want_evs);

  std::set<std::tuple<std::string, std::string, int64_t, std::string>> parts;
  auto pq = store.prepare(
      "SELECT ev.name, p.role, p.ord, en.name FROM event_participants p "
      "JOIN events ev ON ev.pk = p.event_pk JOIN entities en ON en.pk = p.entity_pk");
  while (pq.step()) parts.insert({pq.text(0), pq.text(1), pq.int64(2), pq.text(3)});
  std::set<std::tuple<std::string, std::string, int64_t, std::string>> want_parts = {
      {"GraspingSomething_itfB", "objectActedOn", 0, "Cup_80jZ"},
      {"GraspingSomething_itfB", "performedBy", 0, "RightHand_tFgE"},
      {"PlacingSomething_x1Qa", "objectActedOn", 0, "Cup_80jZ"},
      {"PlacingSomething_x1Qa", "performedBy", 0, "RightHand_tFgE"},
      {"TouchingSituation_zqwI", "inContact", 0, "SinkDrawerLeftMiddle_jqU4"},
      {"TouchingSituation_zqwI", "inContact", 1, "Cup_80jZ"},
      {"SupportedBySituation_k2Lm", "isSupported", 0, "Cup_80jZ"},
      {"SupportedBySituation_k2Lm", "isSupporting", 0, "SinkDrawerLeftMiddle_jqU4"},
      {"OpeningDrawer_9PzX", "objectActedOn", 0, "SinkDrawerLeftMiddle_jqU4"},
      {"OpeningDrawer_9PzX", "performedBy", 0, "LeftHand_Q1wE"},
  };
  CHECK(parts == want_parts);
}

TEST_CASE("options fill in what the log leaves out; the span defaults to the events'") {
  TempDir dir("ingest_opts");
  write_file(dir.file("EventData_x.json"), small_log("ep_x"));
  auto store = db::Store::open(dir.file("kb.db"));
  ingest::Options o;
  o.kitchen = "K2";
  o.human = "ALICE";
  o.context = "LUNCH";
  o.table = "round";
  ingest::ingest_paths(store, {dir.file("EventData_x.json")}, o);
  auto ep = store.prepare(
      "SELECT kitchen, human, context, table_name, start_time, end_time FROM episodes");
  REQUIRE(ep.step());
  CHECK(ep.text(0) == "K2");
  CHECK(ep.text(1) == "ALICE");
  CHECK(ep.text(2) == "LUNCH");
  CHECK(ep.text(3) == "round");
  CHECK(ep.real(4) == 1.0);  // the only event's start and end
  CHECK(ep.real(5) == 2.5);
}

TEST_CASE("RawData in both forms, concatenated or one per line, gives exactly its samples") {
  auto frames = make_frames(400);
  auto want = expected_samples(frames);
  struct Variant {
    const char* name;
    Form form;
    const char* sep;
  };
  for (auto v : {Variant{"legacy, one per line", Form::Legacy, "\n"},
                 Variant{"legacy, concatenated", Form::Legacy, ""},
                 Variant{"newer, one per line", Form::Newer, "\r\n"},
                 Variant{"newer, concatenated", Form::Newer, " "}}) {
    SECTION(v.name) {
      TempDir dir("ingest_raw");
      write_file(dir.file("EventData_r.json"), small_log("ep_r"));
      write_file(dir.file("RawData_r.json"), stream_json(frames, v.form, v.sep));
      auto store = db::Store::open(dir.file("kb.db"));
      auto rep = ingest::ingest_paths(store, {dir.path().string()}, opts_default());
      REQUIRE(rep.episodes.size() == 1);
      size_t total = 0;
      for (const auto& [a, s] : want) total += s.size();
      CHECK(rep.episodes[0].samples == total);
      check_same(stored_samples(store, "ep_r"), want);
      // Actors the event log does not declare: kind other, class = id prefix.
      auto q = store.prepare(
          "SELECT name, class, kind FROM entities WHERE kind = 'other' ORDER BY name");
      REQUIRE(q.step());
      CHECK(q.text(0) == "SpoonSoup_x9");
      CHECK(q.text(1) == "SpoonSoup");
      REQUIRE(q.step());
      CHECK(q.text(0) ==
            "T\xc3\xa4sse_\xc3\xbc"
            "1");
      CHECK(q.text(1) == "T\xc3\xa4sse");
      CHECK_FALSE(q.step());
      CHECK(count(store,
                  "SELECT count(*) FROM entities WHERE name = 'Cup_80jZ' AND kind = 'object'") ==
            1);
    }
  }
}

TEST_CASE("a pose stream larger than one read window gives exactly the samples written") {
  auto frames = make_frames(3000);
  auto want = expected_samples(frames);
  std::string concatenated = stream_json(frames, Form::Legacy, "");
  std::string lines = stream_json(frames, Form::Newer, "\n");
  size_t max_frame = 0;
  for (const auto& f : frames) {
    max_frame = std::max({max_frame, frame_json(f.front().s.t, f, Form::Legacy).size(),
                          frame_json(f.front().s.t, f, Form::Newer).size() + 1});
  }
  // Windows that cut frames, numbers, strings and the 2-byte UTF-8 characters everywhere;
  // the smallest holds just one frame.
  for (size_t window :
       {max_frame, max_frame + 1, max_frame * 3 / 2 + 7, size_t{4096}, size_t{65537}}) {
    for (int variant = 0; variant < 2; ++variant) {
      DYNAMIC_SECTION("window " << window << (variant ? " newer/lines" : " legacy/concatenated")) {
        TempDir dir("ingest_window");
        write_file(dir.file("EventData_w.json"), small_log("ep_w"));
        const std::string& data = variant ? lines : concatenated;
        REQUIRE(data.size() > 50 * window / 10);
        write_file(dir.file("RawData_w.json"), data);
        auto store = db::Store::open(dir.file("kb.db"));
        ingest::Options o;
        o.rawdata_window = window;
        o.rawdata_batch = window;
        ingest::ingest_paths(store, {dir.path().string()}, o);
        check_same(stored_samples(store, "ep_w"), want);
      }
    }
  }
}

TEST_CASE("files pair into episodes by id in both naming forms, recursively") {
  TempDir dir("ingest_pair");
  auto frames = make_frames(10);
  write_file(dir.file("a/EventData_one.json"), small_log("one"));
  write_file(dir.file("a/RawData_one.json"), stream_json(frames, Form::Newer, "\n"));
  write_file(dir.file("b/deeper/two_EventData.json"), small_log("two"));
  write_file(dir.file("b/deeper/two_RawData.json"), stream_json(frames, Form::Legacy, "\n"));
  write_file(dir.file("c/breakfast.json"), small_log("lone"));  // has "format"
  write_file(dir.file("c/RawData_breakfast.json"), stream_json(frames, Form::Legacy, ""));
  write_file(dir.file("c/notes.txt"), "hello");
  write_file(dir.file("c/config.json"), R"({"some": "config"})");
  write_file(dir.file("d/RawData_orphan.json"), stream_json(frames, Form::Legacy, ""));
  auto store = db::Store::open(dir.file("kb.db"));
  auto rep = ingest::ingest_paths(store, {dir.path().string()}, opts_default());
  std::map<std::string, uint64_t> samples;
  for (const auto& e : rep.episodes) {
    CHECK(e.status == EpisodeResult::Status::Added);
    samples[e.name] = e.samples;
  }
  size_t per = 0;
  for (const auto& f : frames) per += f.size();
  CHECK(samples == std::map<std::string, uint64_t>{{"one", per}, {"two", per}, {"lone", per}});
  // Skipped, once each: the text file, the JSON without format, the orphan RawData, the db.
  auto has = [&](const std::string& needle) {
    int n = 0;
    for (const auto& s : rep.skipped) n += s.find(needle) != std::string::npos;
    return n;
  };
  CHECK(has("notes.txt") == 1);
  CHECK(has("config.json") == 1);
  CHECK(has("RawData_orphan.json") == 1);
  CHECK(count(store, "SELECT count(*) FROM episodes") == 3);
}

TEST_CASE("re-ingesting identical content is a no-op") {
  TempDir dir("ingest_idem");
  write_file(dir.file("EventData_i.json"), kEventLog);
  write_file(dir.file("RawData_i.json"), stream_json(make_frames(50), Form::Legacy, "\n"));
  auto store = db::Store::open(dir.file("kb.db"));
  ingest::ingest_paths(store, {dir.path().string()}, opts_default());
  auto before = snapshot(store);
  for (int jobs : {1, 2}) {
    ingest::Options o;
    o.jobs = jobs;
    auto rep = ingest::ingest_paths(store, {dir.path().string()}, o);
    REQUIRE(rep.episodes.size() == 1);
    CHECK(rep.episodes[0].status == EpisodeResult::Status::Unchanged);
    CHECK(snapshot(store) == before);
  }
  // Moving the files does not change the content.
  TempDir moved("ingest_idem_moved");
  std::filesystem::copy(dir.file("EventData_i.json"), moved.file("EventData_i.json"));
  std::filesystem::copy(dir.file("RawData_i.json"), moved.file("RawData_i.json"));
  auto rep = ingest::ingest_paths(store, {moved.path().string()}, opts_default());
  CHECK(rep.episodes[0].status == EpisodeResult::Status::Unchanged);
  CHECK(snapshot(store) == before);
}

TEST_CASE("different content under an existing name conflicts unless replace") {
  TempDir dir("ingest_conflict");
  TempDir dir2("ingest_conflict2");
  write_file(dir.file("EventData_c.json"), small_log("same_name"));
  write_file(dir.file("RawData_c.json"), stream_json(make_frames(30), Form::Legacy, "\n"));
  write_file(dir2.file("EventData_c.json"),
             small_log("same_name", R"(, {"id": "Bowl_1", "class": "Bowl"})"));
  write_file(dir2.file("RawData_c.json"), stream_json(make_frames(60), Form::Newer, "\n"));
  auto store = db::Store::open(dir.file("kb.db"));
  ingest::ingest_paths(store, {dir.path().string()}, opts_default());
  auto before = snapshot(store);
  try {
    ingest::ingest_paths(store, {dir2.path().string()}, opts_default());
    FAIL("expected a conflict");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::Conflict);
    CHECK(std::string(e.what()).find("same_name") != std::string::npos);
    CHECK(std::string(e.what()).find("--replace") != std::string::npos);
  }
  CHECK(snapshot(store) == before);

  // A different --human is different content too.
  ingest::Options other_human;
  other_human.human = "BOB";
  CHECK_THROWS_AS(ingest::ingest_paths(store, {dir.path().string()}, other_human), Error);
  CHECK(snapshot(store) == before);

  ingest::Options rep_opts;
  rep_opts.replace = true;
  auto rep = ingest::ingest_paths(store, {dir2.path().string()}, rep_opts);
  REQUIRE(rep.episodes.size() == 1);
  CHECK(rep.episodes[0].status == EpisodeResult::Status::Replaced);
  CHECK(count(store, "SELECT count(*) FROM episodes") == 1);
  CHECK(count(store, "SELECT count(*) FROM entities WHERE name = 'Bowl_1'") == 1);
  check_same(stored_samples(store, "same_name"), expected_samples(make_frames(60)));
  // Nothing of the old episode is left behind.
  CHECK(count(store,
              "SELECT count(*) FROM entities WHERE episode_id NOT IN (SELECT id FROM episodes)") ==
        0);
  CHECK(
      count(store,
            "SELECT count(*) FROM pose_chunks WHERE entity_pk NOT IN (SELECT pk FROM entities)") ==
      0);
  // Replacing with the same content again is a no-op.
  rep = ingest::ingest_paths(store, {dir2.path().string()}, rep_opts);
  CHECK(rep.episodes[0].status == EpisodeResult::Status::Unchanged);
}

TEST_CASE("keep_going lands the good episodes and lists the bad ones") {
  TempDir dir("ingest_keep");
  write_file(dir.file("EventData_good1.json"), small_log("good1"));
  write_file(dir.file("RawData_good1.json"), stream_json(make_frames(20), Form::Legacy, "\n"));
  write_file(dir.file("EventData_bad.json"), R"({"format": "robcog-events/1", "events": [)");
  write_file(dir.file("EventData_good2.json"), small_log("good2"));
  write_file(dir.file("EventData_badraw.json"), small_log("badraw"));
  write_file(dir.file("RawData_badraw.json"),
             "{\"timestamp\": 1, \"actors\": []}\n{\"timestamp\": oops}\n");
  for (int jobs : {1, 2}) {
    DYNAMIC_SECTION("jobs " << jobs) {
      auto store = db::Store::open(dir.file(fmt::format("kb{}.db", jobs)));
      // Without keep_going nothing lands.
      ingest::Options strict;
      strict.jobs = jobs;
      CHECK_THROWS_AS(ingest::ingest_paths(store, {dir.path().string()}, strict), Error);
      CHECK(count(store, "SELECT count(*) FROM episodes") == 0);
      ingest::Options o;
      o.keep_going = true;
      o.jobs = jobs;
      auto rep = ingest::ingest_paths(store, {dir.path().string()}, o);
      std::map<std::string, EpisodeResult::Status> st;
      std::map<std::string, std::string> err;
      for (const auto& e : rep.episodes) {
        st[e.name] = e.status;
        err[e.name] = e.error;
      }
      CHECK(st["good1"] == EpisodeResult::Status::Added);
      CHECK(st["good2"] == EpisodeResult::Status::Added);
      CHECK(st["bad"] == EpisodeResult::Status::Failed);
      CHECK(st["badraw"] == EpisodeResult::Status::Failed);
      CHECK(err["bad"].find("EventData_bad.json") != std::string::npos);
      CHECK(err["badraw"].find("RawData_badraw.json: byte 45") != std::string::npos);
      CHECK(count(store, "SELECT count(*) FROM episodes") == 2);
      CHECK(count(store, "SELECT count(*) FROM episodes WHERE name = 'badraw'") == 0);
      CHECK(count(store, "SELECT coalesce(sum(n), 0) FROM pose_chunks") ==
            static_cast<int64_t>(rep.episodes[0].samples + rep.episodes[1].samples +
                                 rep.episodes[2].samples + rep.episodes[3].samples));
    }
  }
}

TEST_CASE("jobs 2 writes the same rows as jobs 1") {
  TempDir dir("ingest_jobs");
  for (int i = 0; i < 5; ++i) {
    write_file(dir.file(fmt::format("EventData_e{}.json", i)), small_log(fmt::format("e{}", i)));
    write_file(dir.file(fmt::format("RawData_e{}.json", i)),
               stream_json(make_frames(200 + 50 * i), i % 2 ? Form::Legacy : Form::Newer, "\n"));
  }
  write_file(dir.file("EventData_e9.json"), kEventLog);  // no RawData
  auto s1 = db::Store::open(dir.file("j1.db"));
  auto s2 = db::Store::open(dir.file("j2.db"));
  auto s3 = db::Store::open(dir.file("j3.db"));
  ingest::Options o1;
  ingest::Options o2;
  o2.jobs = 2;
  o2.rawdata_window = 1500;  // many batches through the bounded queue
  ingest::Options o3;
  o3.jobs = 3;
  ingest::ingest_paths(s1, {dir.path().string()}, o1);
  ingest::ingest_paths(s2, {dir.path().string()}, o2);
  ingest::ingest_paths(s3, {dir.path().string()}, o3);
  CHECK(count(s1, "SELECT count(*) FROM episodes") == 6);
  CHECK(snapshot(s1) == snapshot(s2));
  CHECK(snapshot(s1) == snapshot(s3));
}
