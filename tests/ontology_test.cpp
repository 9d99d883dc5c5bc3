// db/ontology on hand-built hierarchies: the closure each case expects is written out by
// hand from the edges it stores, not read from the code under test.
#include "db/ontology.h"

#include <set>
#include <utility>

#include "reasoner/query.h"
#include "tests/test_support.h"

using placekb::Error;
namespace db = placekb::db;
namespace rs = placekb::reasoner;

namespace {

const std::string kNs = "http://example.org/kitchen.owl#";

db::Ontology kitchen(std::string hash, std::vector<std::pair<std::string, std::string>> edges) {
  db::Ontology o;
  o.name = "kitchen.owl";
  o.path = "/data/kitchen.owl";
  o.content_hash = std::move(hash);
  std::set<std::string> names;
  for (auto& [sub, super] : edges) {
    names.insert(sub);
    names.insert(super);
    o.edges.emplace_back(kNs + sub, kNs + super);
  }
  for (const auto& n : names) o.classes.push_back(kNs + n);
  o.prefixes = {{"kitchen", kNs}};
  return o;
}

// Every (sub, super) local-name pair the stored closure holds below super.
std::set<std::pair<std::string, std::string>> below(const db::Store& store,
                                                    const std::string& super) {
  rs::Session s(store);
  rs::SubclassCursor c(s, std::nullopt, rs::TypeRef(kNs + super));
  std::set<std::pair<std::string, std::string>> out;
  while (c.next()) out.emplace(c.sub(), c.super());
  return out;
}

}  // namespace

TEST_CASE("the closure of a stored hierarchy is transitive and reflexive", "[ontology]") {
  placekb::test::TempDir dir{"ontology"};
  auto store = db::Store::open(dir.file("o.db"));
  // Bowl < Container < Thing, Cup < Container, Spoon < Cutlery < Thing
  auto o = kitchen("xxh64:1", {{"Bowl", "Container"},
                               {"Cup", "Container"},
                               {"Container", "Thing"},
                               {"Spoon", "Cutlery"},
                               {"Cutlery", "Thing"}});
  CHECK(db::store_ontology(store, o, false) == db::OntologyStatus::Added);

  using P = std::pair<std::string, std::string>;
  CHECK(below(store, "Container") ==
        std::set<P>{{"Container", "Container"}, {"Bowl", "Container"}, {"Cup", "Container"}});
  CHECK(below(store, "Thing") == std::set<P>{{"Thing", "Thing"},
                                             {"Container", "Thing"},
                                             {"Bowl", "Thing"},
                                             {"Cup", "Thing"},
                                             {"Cutlery", "Thing"},
                                             {"Spoon", "Thing"}});
  CHECK(below(store, "Spoon") == std::set<P>{{"Spoon", "Spoon"}});

  auto list = db::list_ontologies(store);
  REQUIRE(list.size() == 1);
  CHECK(list[0].name == "kitchen.owl");
  CHECK(list[0].classes == 6);  // Bowl, Cup, Container, Thing, Spoon, Cutlery
  CHECK(list[0].edges == 5);
  CHECK(db::namespace_of(store, "kitchen") == kNs);
}

TEST_CASE("same content is unchanged, other content conflicts unless replaced", "[ontology]") {
  placekb::test::TempDir dir{"ontology"};
  auto store = db::Store::open(dir.file("o.db"));
  auto v1 = kitchen("xxh64:1", {{"Bowl", "Container"}, {"Container", "Thing"}});
  auto v2 = kitchen("xxh64:2", {{"Bowl", "Dish"}, {"Dish", "Thing"}});
  REQUIRE(db::store_ontology(store, v1, false) == db::OntologyStatus::Added);
  CHECK(db::store_ontology(store, v1, false) == db::OntologyStatus::Unchanged);

  try {
    db::store_ontology(store, v2, false);
    FAIL("a changed ontology was stored without replace");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::Conflict);
  }
  using P = std::pair<std::string, std::string>;
  // The refused call left the first version's closure in place.
  CHECK(below(store, "Container") ==
        std::set<P>{{"Container", "Container"}, {"Bowl", "Container"}});

  CHECK(db::store_ontology(store, v2, true) == db::OntologyStatus::Replaced);
  CHECK(below(store, "Container") == std::set<P>{{"Container", "Container"}});
  CHECK(below(store, "Dish") == std::set<P>{{"Dish", "Dish"}, {"Bowl", "Dish"}});
}

TEST_CASE("removing an ontology takes its classes out of the closure", "[ontology]") {
  placekb::test::TempDir dir{"ontology"};
  auto store = db::Store::open(dir.file("o.db"));
  auto a = kitchen("xxh64:1", {{"Bowl", "Container"}});
  auto b = a;
  b.name = "more.owl";
  b.content_hash = "xxh64:3";
  b.edges = {{kNs + "Cup", kNs + "Container"}};
  b.classes = {kNs + "Cup", kNs + "Container"};
  db::store_ontology(store, a, false);
  db::store_ontology(store, b, false);
  using P = std::pair<std::string, std::string>;
  CHECK(below(store, "Container") ==
        std::set<P>{{"Container", "Container"}, {"Bowl", "Container"}, {"Cup", "Container"}});

  db::remove_ontology(store, "/somewhere/else/kitchen.owl");  // by the path's file name
  CHECK(below(store, "Container") == std::set<P>{{"Container", "Container"}, {"Cup", "Container"}});
  CHECK(db::list_ontologies(store).size() == 1);
  try {
    db::remove_ontology(store, "kitchen.owl");
    FAIL("removing an absent ontology succeeded");
  } catch (const Error& e) {
    CHECK(e.kind() == Error::Kind::NotFound);
  }
}
