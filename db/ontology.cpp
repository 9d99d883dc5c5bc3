#include "db/ontology.h"

#include <fmt/format.h>

#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <unordered_map>

namespace placekb::db {

std::string_view iri_local_name(std::string_view iri) {
  auto p = iri.find_last_of("#/");
  return p == std::string_view::npos ? iri : iri.substr(p + 1);
}

namespace {

void insert_triples(const Store& store, const char* owner_col, int64_t owner,
                    const std::vector<Triple>& triples) {
  auto st = store.prepare(fmt::format(
      "INSERT INTO rdf_triples({}, s, p, o, o_type, o_lang) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
      owner_col));
  for (const Triple& t : triples) {
    st.bind(1, owner).bind(2, t.s).bind(3, t.p).bind(4, t.o).bind(5, t.o_type);
    if (t.o_type) {
      st.bind(6, t.o_lang);
    } else {
      st.bind(6, nullptr);
    }
    st.run();
  }
}

void insert_prefixes(const Store& store, const char* owner_col, int64_t owner,
                     const Prefixes& prefixes) {
  auto st = store.prepare(
      fmt::format("INSERT INTO namespaces(prefix, iri, {}) VALUES (?1, ?2, ?3)", owner_col));
  std::set<std::pair<std::string, std::string>> seen;
  for (const auto& [prefix, iri] : prefixes) {
    if (prefix.empty() || !seen.insert({prefix, iri}).second) continue;
    st.bind(1, prefix).bind(2, iri).bind(3, owner).run();
  }
}

// class_closure from every ontology's edges: for each class, all classes above it.
void rebuild_closure(const Store& store) {
  store.exec("DELETE FROM class_closure");
  std::unordered_map<std::string, std::vector<std::string>> up;
  {
    auto q = store.prepare("SELECT DISTINCT sub, super FROM ontology_subclass");
    while (q.step()) up[q.text(0)].push_back(q.text(1));
  }
  auto ins = store.prepare(
      "INSERT OR IGNORE INTO class_closure(super, sub, super_local, sub_local) "
      "VALUES (?1, ?2, ?3, ?4)");
  for (const auto& [sub, _] : up) {
    std::set<std::string> seen;
    std::vector<const std::string*> todo{&sub};
    while (!todo.empty()) {
      const std::string* c = todo.back();
      todo.pop_back();
      auto it = up.find(*c);
      if (it == up.end()) continue;
      for (const auto& s : it->second) {
        if (s != sub && seen.insert(s).second) todo.push_back(&s);
      }
    }
    for (const auto& s : seen) {
      ins.bind(1, s).bind(2, sub).bind(3, iri_local_name(s)).bind(4, iri_local_name(sub)).run();
    }
  }
}

}  // namespace

OntologyStatus store_ontology(const Store& store, const Ontology& o, bool replace) {
  Transaction txn(store);
  OntologyStatus status = OntologyStatus::Added;
  {
    auto find = store.prepare("SELECT id, content_hash FROM ontologies WHERE name = ?1");
    find.bind(1, o.name);
    if (find.step()) {
      if (find.text(1) == o.content_hash) return OntologyStatus::Unchanged;
      if (!replace) {
        throw Error(Error::Kind::Conflict,
                    fmt::format("{}: ontology '{}' is stored with different content (use "
                                "--replace to replace it)",
                                o.path, o.name));
      }
      auto del = store.prepare("DELETE FROM ontologies WHERE id = ?1");
      del.bind(1, find.int64(0)).run();
      status = OntologyStatus::Replaced;
    }
  }
  auto ins = store.prepare(
      "INSERT INTO ontologies(name, path, content_hash, classes) VALUES (?1, ?2, ?3, ?4)");
  ins.bind_all(o.name, o.path, o.content_hash, static_cast<int64_t>(o.classes.size())).run();
  const int64_t id = store.last_insert_rowid();
  auto edge = store.prepare(
      "INSERT OR IGNORE INTO ontology_subclass(ontology_id, sub, super) VALUES (?1, ?2, ?3)");
  for (const auto& [sub, super] : o.edges) edge.bind(1, id).bind(2, sub).bind(3, super).run();
  insert_prefixes(store, "ontology_id", id, o.prefixes);
  insert_triples(store, "ontology_id", id, o.triples);
  rebuild_closure(store);
  txn.commit();
  return status;
}

void remove_ontology(const Store& store, std::string_view name) {
  Transaction txn(store);
  std::string file = std::filesystem::path(std::string(name)).filename().string();
  auto del = store.prepare("DELETE FROM ontologies WHERE name = ?1 OR name = ?2");
  del.bind(1, name).bind(2, file).run();
  if (store.changes() == 0) {
    throw Error(Error::Kind::NotFound, fmt::format("no ontology '{}'", name));
  }
  rebuild_closure(store);
  txn.commit();
}

std::vector<OntologyInfo> list_ontologies(const Store& store) {
  std::vector<OntologyInfo> out;
  auto q = store.prepare(
      "SELECT o.name, o.path, o.ingested_at, o.classes,"
      " (SELECT count(*) FROM ontology_subclass e WHERE e.ontology_id = o.id),"
      " (SELECT count(*) FROM rdf_triples t WHERE t.ontology_id = o.id)"
      " FROM ontologies o ORDER BY o.id");
  while (q.step()) {
    out.push_back({q.text(0), q.text(1), q.text(2), q.int64(3), q.int64(4), q.int64(5)});
  }
  return out;
}

void store_episode_rdf(const Store& store, int64_t episode_id, const Prefixes& prefixes,
                       const std::vector<Triple>& triples) {
  insert_prefixes(store, "episode_id", episode_id, prefixes);
  insert_triples(store, "episode_id", episode_id, triples);
}

std::optional<std::string> namespace_of(const Store& store, std::string_view prefix) {
  auto q = store.cached("SELECT iri FROM namespaces WHERE prefix = ?1 ORDER BY rowid LIMIT 1");
  q->bind(1, prefix);
  if (q->step()) return q->text(0);
  static const std::map<std::string, std::string, std::less<>> known = {
      {"rdf", "http://www.w3.org/1999/02/22-rdf-syntax-ns#"},
      {"rdfs", "http://www.w3.org/2000/01/rdf-schema#"},
      {"owl", "http://www.w3.org/2002/07/owl#"},
      {"xsd", "http://www.w3.org/2001/XMLSchema#"},
      {"dc", "http://purl.org/dc/elements/1.1/"},
      {"dcterms", "http://purl.org/dc/terms/"},
      {"eor", "http://dublincore.org/2000/03/13/eor#"},
      {"foaf", "http://xmlns.com/foaf/0.1/"},
      {"serql", "http://www.openrdf.org/schema/serql#"},
      {"skos", "http://www.w3.org/2004/02/skos/core#"},
      {"void", "http://rdfs.org/ns/void#"},
      {"knowrob", "http://knowrob.org/kb/knowrob.owl#"},
      {"knowrob_sim", "http://knowrob.org/kb/knowrob_sim.owl#"},
      {"knowrob_u", "http://knowrob.org/kb/knowrob_u.owl#"},
      {"log", "http://knowrob.org/kb/unreal_log.owl#"},
      {"ameva_log", "http://knowrob.org/kb/ameva_log.owl#"},  // USemLog's (SPEC §12)
      {"u_map", "http://knowrob.org/kb/u_map.owl#"},
  };
  auto it = known.find(prefix);
  if (it != known.end()) return it->second;
  return std::nullopt;
}

}  // namespace placekb::db
