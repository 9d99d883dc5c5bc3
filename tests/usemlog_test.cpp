// USemLog (RobCoG 2021 on) event logs, <id>_ED.owl, are episodes (SPEC §12, issue 23's
// first slice). The real episode is checked against values read from its XML with libxml2
// XPath (independent of raptor2 and of the ingester's mapping), and against hand-checked
// counts and times from the file.
#include <fmt/format.h>
#include <libxml/parser.h>
#include <libxml/xpath.h>
#include <libxml/xpathInternals.h>

#include <filesystem>
#include <map>
#include <set>
#include <tuple>

#include "base/error.h"
#include "ingest/ingest.h"
#include "reasoner/query.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;

namespace {

constexpr const char* kEpisodeFile = "usemlog/1d08d2a80-b711-11eb-aa6a-eba4eb72d71d_ED.owl";
constexpr const char* kId = "1d08d2a80-b711-11eb-aa6a-eba4eb72d71d";
constexpr const char* kKnowrob = "http://knowrob.org/kb/knowrob.owl#";
constexpr const char* kLog = "http://knowrob.org/kb/ameva_log.owl#";

// The string values an XPath expression selects, from a document parsed with its
// entities (&log; ...) substituted.
class Xml {
 public:
  explicit Xml(const std::string& path) {
    doc_ = xmlReadFile(path.c_str(), nullptr, XML_PARSE_NOENT | XML_PARSE_NONET);
    REQUIRE(doc_ != nullptr);
    ctx_ = xmlXPathNewContext(doc_);
    xmlXPathRegisterNs(ctx_, BAD_CAST "rdf",
                       BAD_CAST "http://www.w3.org/1999/02/22-rdf-syntax-ns#");
    xmlXPathRegisterNs(ctx_, BAD_CAST "owl", BAD_CAST "http://www.w3.org/2002/07/owl#");
    xmlXPathRegisterNs(ctx_, BAD_CAST "knowrob", BAD_CAST kKnowrob);
  }
  ~Xml() {
    xmlXPathFreeContext(ctx_);
    xmlFreeDoc(doc_);
  }
  Xml(const Xml&) = delete;
  Xml& operator=(const Xml&) = delete;
  std::vector<std::string> strings(const std::string& expr, xmlNodePtr at = nullptr) {
    std::vector<std::string> out;
    for (xmlNodePtr n : nodes(expr, at)) {
      xmlChar* s = xmlNodeGetContent(n);
      out.emplace_back(s ? reinterpret_cast<const char*>(s) : "");
      xmlFree(s);
    }
    return out;
  }
  std::string one(const std::string& expr, xmlNodePtr at) {
    auto v = strings(expr, at);
    REQUIRE(v.size() == 1);
    return v[0];
  }
  std::vector<xmlNodePtr> nodes(const std::string& expr, xmlNodePtr at = nullptr) {
    ctx_->node = at ? at : xmlDocGetRootElement(doc_);
    xmlXPathObjectPtr r = xmlXPathEvalExpression(BAD_CAST expr.c_str(), ctx_);
    REQUIRE(r != nullptr);
    std::vector<xmlNodePtr> out;
    if (r->nodesetval) {
      for (int i = 0; i < r->nodesetval->nodeNr; ++i) out.push_back(r->nodesetval->nodeTab[i]);
    }
    xmlXPathFreeObject(r);
    return out;
  }

 private:
  xmlDocPtr doc_ = nullptr;
  xmlXPathContextPtr ctx_ = nullptr;
};

std::string local(const std::string& iri) {
  return iri.substr(iri.rfind('#') + 1);
}
double timepoint(const std::string& iri) {
  return std::stod(iri.substr(iri.rfind("timepoint_") + 10));
}

// What the XML says of the events: individuals with a start time, except the experiment.
struct Expected {
  std::map<std::string, int64_t> types;                                  // local type -> count
  std::map<std::string, std::pair<double, double>> times;                // event -> start, end
  std::set<std::tuple<std::string, std::string, std::string>> contacts;  // event, a, b
  std::set<std::tuple<std::string, std::string, std::string>> supports;  // event, o, s
  std::set<std::string> participants;
  std::pair<double, double> span;
  size_t sub_actions = 0;
};

Expected expected(const std::string& path) {
  Xml xml(path);
  Expected want;
  const std::string exp = std::string(kKnowrob) + "AmevaExperiment";
  for (xmlNodePtr n : xml.nodes("//owl:NamedIndividual[knowrob:startTime]")) {
    const std::string name = local(xml.one("@rdf:about", n));
    const std::string type = xml.one("rdf:type/@rdf:resource", n);
    const std::pair<double, double> t{timepoint(xml.one("knowrob:startTime/@rdf:resource", n)),
                                      timepoint(xml.one("knowrob:endTime/@rdf:resource", n))};
    if (type == exp) {
      want.span = t;
      continue;
    }
    ++want.types[local(type)];
    want.times[name] = t;
    auto in = xml.strings("knowrob:inContact/@rdf:resource", n);
    if (!in.empty()) {
      REQUIRE(in.size() == 2);
      want.contacts.insert({name, local(in[0]), local(in[1])});
      want.contacts.insert({name, local(in[1]), local(in[0])});  // inContact is symmetric
    }
    auto o = xml.strings("knowrob:isSupported/@rdf:resource", n);
    auto s = xml.strings("knowrob:isSupporting/@rdf:resource", n);
    if (!o.empty() || !s.empty()) {
      REQUIRE(o.size() == 1);
      REQUIRE(s.size() == 1);
      want.supports.insert({name, local(o[0]), local(s[0])});
    }
    for (const auto& p :
         xml.strings("knowrob:inContact/@rdf:resource | knowrob:isSupported/@rdf:resource | "
                     "knowrob:isSupporting/@rdf:resource",
                     n)) {
      want.participants.insert(local(p));
    }
  }
  want.sub_actions = xml.strings("//knowrob:subAction").size();
  return want;
}

}  // namespace

TEST_CASE("a USemLog event log (_ED.owl) is an episode: events, times, contacts, supports") {
  auto file = shared_file(kEpisodeFile);
  if (!file) return;
  const Expected want = expected(file->string());
  // Hand-checked in the file: 25 + 25 events, the experiment from 8.52741 to 46.417889 s.
  REQUIRE(want.types ==
          std::map<std::string, int64_t>{{"SupportedBySituation", 25}, {"TouchingSituation", 25}});
  REQUIRE(want.span == std::pair<double, double>{8.52741, 46.417889});

  TempDir dir("usemlog");
  auto store = db::Store::open(dir.file("kb.db"));
  auto rep = ingest::ingest_paths(store, {file->string()}, ingest::Options{});
  REQUIRE(rep.episodes.size() == 1);
  CHECK(rep.ontologies.empty());  // its 12 class declarations do not make it an ontology
  // No knowrob:experiment literal: the name is the file's id (SPEC §1), which is also
  // the experiment individual's local name.
  CHECK(rep.episodes[0].name == kId);

  reasoner::Session session(store);
  {
    reasoner::EpisodeCursor ep(session);
    REQUIRE(ep.next());
    CHECK(ep.name() == kId);
    CHECK(ep.start() == want.span.first);
    CHECK(ep.end() == want.span.second);
    CHECK_FALSE(ep.next());
  }

  // The events, without the experiment (it is the episode).
  std::map<std::string, int64_t> types;
  std::map<std::string, std::pair<double, double>> times;
  {
    reasoner::EventFilter f;
    f.episode = kId;
    reasoner::EventCursor ev(session, f);
    while (ev.next()) {
      ++types[std::string(ev.type())];
      times[std::string(ev.name())] = {*ev.start(), *ev.end()};
    }
  }
  CHECK(types == want.types);
  CHECK(times == want.times);
  // Hand-checked: the first TouchingSituation in the file.
  CHECK(times["4cFKajVKTdnTKjGSvwqo8w"] == std::pair<double, double>{8.52741, 25.667191});
  {
    reasoner::EventFilter f;
    f.type = reasoner::TypeRef::of(std::string(kKnowrob) + "AmevaExperiment", "AmevaExperiment");
    reasoner::EventCursor none(session, f);
    CHECK_FALSE(none.next());
    f.include_experiment = true;
    reasoner::EventCursor one(session, f);
    REQUIRE(one.next());
    CHECK(one.name() == kId);
  }

  {  // SPEC §12: the 2016 logs' knowrob_sim: event classes name USemLog's knowrob: ones.
    reasoner::EventFilter f;
    f.type = reasoner::TypeRef::of("http://knowrob.org/kb/knowrob_sim.owl#TouchingSituation",
                                   "TouchingSituation");
    int64_t n = 0;
    for (reasoner::EventCursor ev(session, f); ev.next();) ++n;
    CHECK(n == want.types.at("TouchingSituation"));
    f.type = reasoner::TypeRef::of("http://knowrob.org/kb/knowrob_u.owl#TouchingSituation",
                                   "TouchingSituation");
    reasoner::EventCursor none(session, f);
    CHECK_FALSE(none.next());
  }

  std::set<std::tuple<std::string, std::string, std::string>> contacts, supports;
  for (reasoner::ContactCursor c(session); c.next();)
    contacts.insert({std::string(c.event()), std::string(c.a()), std::string(c.b())});
  for (reasoner::SupportCursor c(session); c.next();)
    supports.insert({std::string(c.event()), std::string(c.object()), std::string(c.surface())});
  CHECK(contacts == want.contacts);
  CHECK(supports == want.supports);
  CHECK(supports.size() == 25);
  {  // Hand-checked: the cup rests on nJTVAbp2DUmWmS8ztMxN9g from 8.666344 to 25.667191 s.
    reasoner::SupportFilter f;
    f.object = "2Spo7VY_TUqrog7CO9eaYg";
    f.surface = "nJTVAbp2DUmWmS8ztMxN9g";
    reasoner::SupportCursor c(session, f);
    REQUIRE(c.next());
    CHECK(c.start() == 8.666344);
    CHECK(c.end() == 25.667191);
  }

  // The participants are untyped in the event log (a semantic map types them): stored as
  // an individual without rdf:type is, owl:Thing, never a class made of the random id.
  std::set<std::string> names;
  auto en = store.prepare("SELECT name, class, class_iri, kind FROM entities");
  while (en.step()) {
    names.insert(en.text(0));
    INFO(en.text(0));
    CHECK(en.text(1) == "Thing");
    CHECK(en.text(2) == "http://www.w3.org/2002/07/owl#Thing");
    CHECK(en.text(3) == "other");
  }
  CHECK(names == want.participants);
  CHECK(count(store, "SELECT count(*) FROM sub_actions") == static_cast<int64_t>(want.sub_actions));

  // What maps to no event or entity stays a triple: the task, the map, inEpisode.
  {
    reasoner::TripleFilter f;
    f.p = std::string(kKnowrob) + "performedTask";
    reasoner::TripleCursor t(session, f);
    REQUIRE(t.next());
    CHECK(t.s() == std::string(kLog) + kId);
    CHECK(t.o() == std::string(kLog) + "StackCupsInIAI");
    CHECK_FALSE(t.next());
  }
  CHECK(count(store, fmt::format("SELECT count(*) FROM rdf_triples WHERE p = '{}inEpisode'",
                                 kKnowrob)) == 50);

  // Re-ingest is a no-op.
  auto again = ingest::ingest_paths(store, {file->string()}, ingest::Options{});
  REQUIRE(again.episodes.size() == 1);
  CHECK(again.episodes[0].status == ingest::EpisodeResult::Status::Unchanged);
}

TEST_CASE("an OWL file with an AmevaExperiment individual is an episode under any name") {
  auto file = shared_file(kEpisodeFile);
  if (!file) return;
  TempDir dir("usemlog_lone");
  std::filesystem::copy_file(*file, dir.file("stack_cups.owl"));
  auto store = db::Store::open(dir.file("kb.db"));
  auto rep = ingest::ingest_paths(store, {dir.file("stack_cups.owl")}, ingest::Options{});
  CHECK(rep.ontologies.empty());
  REQUIRE(rep.episodes.size() == 1);
  CHECK(rep.episodes[0].name == "stack_cups");  // no knowrob:experiment: the file's id
  CHECK(count(store, "SELECT count(*) FROM events WHERE type <> 'AmevaExperiment'") == 50);
  // The experiment's individual names the episode too (SPEC §9).
  reasoner::Session session(store);
  reasoner::EventFilter f;
  f.episode = kId;
  reasoner::EventCursor ev(session, f);
  CHECK(ev.next());
}

TEST_CASE("a file named <id>_ED.owl without an experiment individual is malformed input") {
  TempDir dir("usemlog_bad");
  write_file(dir.file("x1_ED.owl"), R"(<?xml version="1.0"?>
<rdf:RDF xmlns:owl="http://www.w3.org/2002/07/owl#"
         xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">
  <owl:Class rdf:about="http://knowrob.org/kb/knowrob.owl#TouchingSituation"/>
  <owl:Class rdf:about="http://knowrob.org/kb/knowrob.owl#AmevaExperiment"/>
</rdf:RDF>
)");
  auto store = db::Store::open(dir.file("kb.db"));
  try {
    ingest::ingest_paths(store, {dir.path().string()}, ingest::Options{});
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::InvalidInput);
    CHECK_THAT(e.what(), Catch::Matchers::Contains("x1_ED.owl: no experiment individual"));
  }
  CHECK(count(store, "SELECT count(*) FROM episodes") == 0);
  CHECK(count(store, "SELECT count(*) FROM ontologies") == 0);
}
