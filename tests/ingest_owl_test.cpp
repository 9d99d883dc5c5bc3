// ingest of RobCoG OWL (RDF/XML) event logs: a hand-written log, and the three real 2016
// logs checked against counts taken from the XML with libxml2 XPath (independent of
// raptor2 and of the ingester's mapping).
#include <fmt/format.h>
#include <libxml/parser.h>
#include <libxml/xpath.h>
#include <libxml/xpathInternals.h>

#include <map>
#include <set>

#include "ingest/event_owl.h"
#include "ingest/ingest.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;

namespace {

const char* kOwl = R"(<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE rdf:RDF[
	<!ENTITY owl "http://www.w3.org/2002/07/owl#">
	<!ENTITY xsd "http://www.w3.org/2001/XMLSchema#">
	<!ENTITY knowrob "http://knowrob.org/kb/knowrob.owl#">
	<!ENTITY rdf "http://www.w3.org/1999/02/22-rdf-syntax-ns#">
	<!ENTITY log "http://knowrob.org/kb/unreal_log.owl#">
	<!ENTITY knowrob_sim "http://knowrob.org/kb/knowrob_sim.owl#">
]>
<rdf:RDF xmlns="http://knowrob.org/kb/unreal_log.owl#" xml:base="http://knowrob.org/kb/unreal_log.owl#" xmlns:owl="http://www.w3.org/2002/07/owl#" xmlns:knowrob="http://knowrob.org/kb/knowrob.owl#" xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:log="http://knowrob.org/kb/unreal_log.owl#" xmlns:knowrob_sim="http://knowrob.org/kb/knowrob_sim.owl#">
	<owl:Ontology rdf:about="http://knowrob.org/kb/unreal_log.owl">
		<owl:imports rdf:resource="package://knowrob_common/owl/knowrob.owl"/>
	</owl:Ontology>
	<owl:ObjectProperty rdf:about="&knowrob;startTime"/>
	<owl:Class rdf:about="&knowrob;GraspingSomething"/>
	<owl:Class rdf:about="&knowrob;Cup"/>
	<owl:NamedIndividual rdf:about="&log;GraspingSomething_g1">
		<rdf:type rdf:resource="&knowrob;GraspingSomething"/>
		<knowrob:objectActedOn rdf:resource="&log;Cup_c1"/>
		<knowrob:performedBy rdf:resource="&log;RightHand_h1"/>
		<knowrob:startTime rdf:resource="&log;timepoint_2.5"/>
		<knowrob:endTime rdf:resource="&log;timepoint_4.25"/>
	</owl:NamedIndividual>
	<owl:NamedIndividual rdf:about="&log;TouchingSituation_t1">
		<rdf:type rdf:resource="&knowrob_sim;TouchingSituation"/>
		<knowrob:taskContext rdf:datatype="&xsd;string">Contact-IslandArea_i1-Cup_c1</knowrob:taskContext>
		<knowrob:startTime rdf:resource="&log;timepoint_0.0"/>
		<knowrob_sim:inContact rdf:resource="&log;IslandArea_i1"/>
		<knowrob_sim:inContact rdf:resource="&log;Cup_c1"/>
		<knowrob:endTime rdf:resource="&log;timepoint_2.5"/>
	</owl:NamedIndividual>
	<owl:NamedIndividual rdf:about="&log;TouchingSituation_t2">
		<rdf:type rdf:resource="&knowrob_sim;TouchingSituation"/>
		<knowrob:startTime rdf:resource="&log;timepoint_5"/>
		<knowrob_sim:inContact rdf:resource="&log;Saucer_undeclared"/>
		<knowrob_sim:inContact rdf:resource="&log;Cup_c1"/>
		<knowrob:endTime rdf:resource="&log;timepoint_6.125"/>
	</owl:NamedIndividual>
	<owl:NamedIndividual rdf:about="&log;Cup_c1"><rdf:type rdf:resource="&knowrob;Cup"/></owl:NamedIndividual>
	<owl:NamedIndividual rdf:about="&log;IslandArea_i1"><rdf:type rdf:resource="&knowrob;IslandArea"/></owl:NamedIndividual>
	<owl:NamedIndividual rdf:about="&log;RightHand_h1"><rdf:type rdf:resource="&knowrob;RightHand"/></owl:NamedIndividual>
	<owl:NamedIndividual rdf:about="&log;timepoint_0.0"><rdf:type rdf:resource="&knowrob;TimePoint"/></owl:NamedIndividual>
	<owl:NamedIndividual rdf:about="&log;timepoint_2.5"><rdf:type rdf:resource="&knowrob;TimePoint"/></owl:NamedIndividual>
	<owl:NamedIndividual rdf:about="&log;UnrealExperiment_u1">
		<rdf:type rdf:resource="&knowrob;UnrealExperiment"/>
		<knowrob:startTime rdf:resource="&log;timepoint_0.0"/>
		<knowrob:subAction rdf:resource="&log;GraspingSomething_g1"/>
		<knowrob:subAction rdf:resource="&log;TouchingSituation_t1"/>
		<knowrob:endTime rdf:resource="&log;timepoint_10.75"/>
		<knowrob:experiment rdf:datatype="&xsd;string">hand_written</knowrob:experiment>
	</owl:NamedIndividual>
</rdf:RDF>
)";

// XPath helpers over a document parsed with entity substitution.
class Xml {
 public:
  explicit Xml(const std::string& path) {
    doc_ = xmlReadFile(path.c_str(), nullptr, XML_PARSE_NOENT | XML_PARSE_NONET);
    REQUIRE(doc_ != nullptr);
    ctx_ = xmlXPathNewContext(doc_);
    xmlXPathRegisterNs(ctx_, BAD_CAST "rdf",
                       BAD_CAST "http://www.w3.org/1999/02/22-rdf-syntax-ns#");
    xmlXPathRegisterNs(ctx_, BAD_CAST "owl", BAD_CAST "http://www.w3.org/2002/07/owl#");
    xmlXPathRegisterNs(ctx_, BAD_CAST "knowrob", BAD_CAST "http://knowrob.org/kb/knowrob.owl#");
    xmlXPathRegisterNs(ctx_, BAD_CAST "knowrob_sim",
                       BAD_CAST "http://knowrob.org/kb/knowrob_sim.owl#");
  }
  ~Xml() {
    xmlXPathFreeContext(ctx_);
    xmlFreeDoc(doc_);
  }
  // The string values of the nodes an expression selects.
  std::vector<std::string> strings(const std::string& expr, xmlNodePtr at = nullptr) {
    ctx_->node = at ? at : xmlDocGetRootElement(doc_);
    xmlXPathObjectPtr r = xmlXPathEvalExpression(BAD_CAST expr.c_str(), ctx_);
    REQUIRE(r != nullptr);
    std::vector<std::string> out;
    if (r->nodesetval) {
      for (int i = 0; i < r->nodesetval->nodeNr; ++i) {
        xmlChar* s = xmlNodeGetContent(r->nodesetval->nodeTab[i]);
        out.emplace_back(s ? reinterpret_cast<const char*>(s) : "");
        xmlFree(s);
      }
    }
    xmlXPathFreeObject(r);
    return out;
  }
  std::vector<xmlNodePtr> nodes(const std::string& expr) {
    ctx_->node = xmlDocGetRootElement(doc_);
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

std::string after(const std::string& s, char c) {
  return s.substr(s.rfind(c) + 1);
}
double timepoint(const std::string& iri) {
  return std::stod(iri.substr(iri.rfind("timepoint_") + 10));
}

}  // namespace

TEST_CASE("a hand-written OWL log maps to events, entities, links and times") {
  TempDir dir("owl_hand");
  write_file(dir.file("EventData_hw.owl"), kOwl);
  auto store = db::Store::open(dir.file("kb.db"));
  ingest::Options o;
  o.kitchen = "KX";
  o.human = "H";
  auto rep = ingest::ingest_paths(store, {dir.path().string()}, o);
  REQUIRE(rep.episodes.size() == 1);
  CHECK(rep.episodes[0].name == "hand_written");

  auto ep =
      store.prepare("SELECT name, kitchen, human, context, start_time, end_time FROM episodes");
  REQUIRE(ep.step());
  CHECK(ep.text(0) == "hand_written");
  CHECK(ep.text(1) == "KX");
  CHECK(ep.text(2) == "H");
  CHECK(ep.text(3) == "UNKNOWN");
  CHECK(ep.real(4) == 0.0);
  CHECK(ep.real(5) == 10.75);

  std::map<std::string, std::tuple<std::string, double, double>> evs;
  auto q =
      store.prepare("SELECT name, type, start_time, end_time, type_iri, task_context FROM events");
  std::map<std::string, std::string> iris, ctxs;
  while (q.step()) {
    evs[q.text(0)] = {q.text(1), q.real(2), q.real(3)};
    iris[q.text(0)] = q.text(4);
    ctxs[q.text(0)] = q.text(5);
  }
  CHECK(evs == std::map<std::string, std::tuple<std::string, double, double>>{
                   {"GraspingSomething_g1", {"GraspingSomething", 2.5, 4.25}},
                   {"TouchingSituation_t1", {"TouchingSituation", 0.0, 2.5}},
                   {"TouchingSituation_t2", {"TouchingSituation", 5.0, 6.125}},
                   {"UnrealExperiment_u1", {"UnrealExperiment", 0.0, 10.75}}});
  CHECK(iris["TouchingSituation_t1"] == "http://knowrob.org/kb/knowrob_sim.owl#TouchingSituation");
  CHECK(ctxs["TouchingSituation_t1"] == "Contact-IslandArea_i1-Cup_c1");

  std::map<std::string, std::tuple<std::string, std::string, std::string>> ents;
  auto e = store.prepare("SELECT name, class, kind, coalesce(class_iri, '') FROM entities");
  while (e.step()) ents[e.text(0)] = {e.text(1), e.text(2), e.text(3)};
  CHECK(ents ==
        std::map<std::string, std::tuple<std::string, std::string, std::string>>{
            {"Cup_c1", {"Cup", "object", "http://knowrob.org/kb/knowrob.owl#Cup"}},
            {"IslandArea_i1",
             {"IslandArea", "surface", "http://knowrob.org/kb/knowrob.owl#IslandArea"}},
            {"RightHand_h1", {"RightHand", "hand", "http://knowrob.org/kb/knowrob.owl#RightHand"}},
            {"Saucer_undeclared", {"Saucer", "other", ""}}});
  // Timepoints are times, never entities.
  CHECK(count(store, "SELECT count(*) FROM entities WHERE name LIKE 'timepoint%'") == 0);

  std::set<std::tuple<std::string, std::string, int64_t, std::string>> parts;
  auto p = store.prepare(
      "SELECT ev.name, p.role, p.ord, en.name FROM event_participants p "
      "JOIN events ev ON ev.pk = p.event_pk JOIN entities en ON en.pk = p.entity_pk");
  while (p.step()) parts.insert({p.text(0), p.text(1), p.int64(2), p.text(3)});
  CHECK(parts == std::set<std::tuple<std::string, std::string, int64_t, std::string>>{
                     {"GraspingSomething_g1", "objectActedOn", 0, "Cup_c1"},
                     {"GraspingSomething_g1", "performedBy", 0, "RightHand_h1"},
                     {"TouchingSituation_t1", "inContact", 0, "IslandArea_i1"},
                     {"TouchingSituation_t1", "inContact", 1, "Cup_c1"},
                     {"TouchingSituation_t2", "inContact", 0, "Saucer_undeclared"},
                     {"TouchingSituation_t2", "inContact", 1, "Cup_c1"}});
  std::set<std::pair<std::string, std::string>> subs;
  auto s = store.prepare(
      "SELECT a.name, b.name FROM sub_actions x JOIN events a ON a.pk = x.parent_pk "
      "JOIN events b ON b.pk = x.child_pk");
  while (s.step()) subs.insert({s.text(0), s.text(1)});
  CHECK(subs == std::set<std::pair<std::string, std::string>>{
                    {"UnrealExperiment_u1", "GraspingSomething_g1"},
                    {"UnrealExperiment_u1", "TouchingSituation_t1"}});
}

TEST_CASE("the kind heuristic for OWL classes") {
  CHECK(ingest::kind_for_class("Island") == "surface");
  CHECK(ingest::kind_for_class("IslandArea") == "surface");
  CHECK(ingest::kind_for_class("SinkDrawerLeftMiddle") == "surface");
  CHECK(ingest::kind_for_class("FridgeDoorBottomShelf") == "surface");
  CHECK(ingest::kind_for_class("KnifeTable") == "object");
  CHECK(ingest::kind_for_class("Cup") == "object");
  CHECK(ingest::kind_for_class("RightHand") == "hand");
  CHECK(ingest::kind_for_class("PlayerCamera") == "camera");
}

TEST_CASE("the three real RobCoG logs: events, entities and times match the XML") {
  std::vector<std::filesystem::path> files;
  for (const char* u : {"u_0", "u_1", "u_2"}) {
    auto f = shared_file(fmt::format("robcog/{}_EventData.owl", u));
    if (!f) return;
    files.push_back(*f);
  }
  TempDir dir("owl_real");
  auto store = db::Store::open(dir.file("kb.db"));
  auto rep = ingest::ingest_paths(store, {files[0].parent_path().string()}, ingest::Options{});
  REQUIRE(rep.episodes.size() == 3);

  for (const auto& path : files) {
    Xml xml(path.string());
    const std::string exp_iri = "http://knowrob.org/kb/knowrob.owl#UnrealExperiment";
    auto names = xml.strings("//owl:NamedIndividual[rdf:type/@rdf:resource='" + exp_iri +
                             "']/knowrob:experiment");
    REQUIRE(names.size() == 1);
    const std::string episode = names[0];
    INFO("episode " << episode);

    // Events: individuals with a start time, by the local name of their type.
    std::map<std::string, int64_t> want_types;
    std::map<std::string, std::pair<double, double>> want_times;
    for (xmlNodePtr n : xml.nodes("//owl:NamedIndividual[knowrob:startTime]")) {
      auto about = xml.strings("@rdf:about", n);
      auto type = xml.strings("rdf:type/@rdf:resource", n);
      auto st = xml.strings("knowrob:startTime/@rdf:resource", n);
      auto en = xml.strings("knowrob:endTime/@rdf:resource", n);
      REQUIRE(about.size() == 1);
      REQUIRE(type.size() == 1);
      REQUIRE(st.size() == 1);
      REQUIRE(en.size() == 1);
      ++want_types[after(type[0], '#')];
      want_times[after(about[0], '#')] = {timepoint(st[0]), timepoint(en[0])};
    }
    // Entities: the other individuals, except time points.
    std::map<std::string, int64_t> want_classes;
    for (const auto& t :
         xml.strings("//owl:NamedIndividual[not(knowrob:startTime) and "
                     "not(rdf:type/@rdf:resource='http://knowrob.org/kb/knowrob.owl#TimePoint')]"
                     "/rdf:type/@rdf:resource")) {
      ++want_classes[after(t, '#')];
    }
    const auto in_contact = xml.strings("//knowrob_sim:inContact").size();
    const auto acted_on = xml.strings("//knowrob:objectActedOn").size();
    const auto sub_actions = xml.strings("//knowrob:subAction").size();

    std::map<std::string, int64_t> got_types, got_classes;
    std::map<std::string, std::pair<double, double>> got_times;
    auto q = store.prepare(
        "SELECT ev.type, ev.name, ev.start_time, ev.end_time FROM events ev JOIN episodes ep "
        "ON ep.id = ev.episode_id WHERE ep.name = ?");
    q.bind(1, episode);
    while (q.step()) {
      ++got_types[q.text(0)];
      got_times[q.text(1)] = {q.real(2), q.real(3)};
    }
    auto c = store.prepare(
        "SELECT en.class, count(*) FROM entities en JOIN episodes ep ON ep.id = en.episode_id "
        "WHERE ep.name = ? GROUP BY 1");
    c.bind(1, episode);
    while (c.step()) got_classes[c.text(0)] = c.int64(1);
    CHECK(got_types == want_types);
    CHECK(got_classes == want_classes);
    CHECK(got_times == want_times);
    auto role_count = [&](const char* role) {
      auto r = store.prepare(
          "SELECT count(*) FROM event_participants p JOIN events ev ON ev.pk = p.event_pk "
          "JOIN episodes ep ON ep.id = ev.episode_id WHERE ep.name = ? AND p.role = ?");
      r.bind(1, episode).bind(2, role);
      REQUIRE(r.step());
      return static_cast<size_t>(r.int64(0));
    };
    CHECK(role_count("inContact") == in_contact);
    CHECK(role_count("objectActedOn") == acted_on);
    auto sa = store.prepare(
        "SELECT count(*) FROM sub_actions s JOIN events ev ON ev.pk = s.parent_pk "
        "JOIN episodes ep ON ep.id = ev.episode_id WHERE ep.name = ?");
    sa.bind(1, episode);
    REQUIRE(sa.step());
    CHECK(static_cast<size_t>(sa.int64(0)) == sub_actions);
    // The episode spans its UnrealExperiment.
    auto span = store.prepare("SELECT start_time, end_time FROM episodes WHERE name = ?");
    span.bind(1, episode);
    REQUIRE(span.step());
    auto exp_name =
        xml.strings("//owl:NamedIndividual[rdf:type/@rdf:resource='" + exp_iri + "']/@rdf:about");
    REQUIRE(exp_name.size() == 1);
    CHECK(span.real(0) == want_times[after(exp_name[0], '#')].first);
    CHECK(span.real(1) == want_times[after(exp_name[0], '#')].second);

    if (episode == "u_0") {  // the issue's reference counts
      CHECK(got_types["UnrealExperiment"] == 1);
      CHECK(got_types["GraspingSomething"] == 4);
      CHECK(got_types["TouchingSituation"] == 64);
      CHECK(got_classes["Bottle"] == 1);  // MondaminBottle_32sydn is typed knowrob:Bottle
    }
  }
}
