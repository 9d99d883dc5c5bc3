// Ontologies (SPEC §9): the class hierarchies of ingested OWL files without an experiment,
// the xmlns prefixes of every ingested OWL file, and their triples (placekb_rdf/3).
//
// This module owns the tables ontologies, ontology_subclass, class_closure, namespaces
// and rdf_triples. class_closure is derived: the transitive closure of the named
// rdfs:subClassOf edges of all stored ontologies, rebuilt whenever one is added or
// removed, so that "a bound type matches its subclasses" is one indexed IN (...) in the
// reasoner's SQL (reasoner/query.cpp reads it; nothing else does).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "db/store.h"

namespace placekb::db {

// One RDF statement as raptor2 reports it. Blank nodes are "_:id".
struct Triple {
  std::string s, p, o;
  std::optional<std::string> o_type;  // set for a literal: its datatype IRI, or ""
  std::string o_lang;                 // a literal's language, or ""
};

using Prefixes = std::vector<std::pair<std::string, std::string>>;  // prefix, namespace IRI

struct Ontology {
  std::string name;                  // the file name (knowrob.owl): the ontology's identity
  std::string path;                  // as given
  std::string content_hash;          // "xxh64:<hex>" of the file's bytes
  std::vector<std::string> classes;  // named classes it declares
  std::vector<std::pair<std::string, std::string>> edges;  // named sub -> named super
  Prefixes prefixes;
  std::vector<Triple> triples;
};

enum class OntologyStatus { Added, Unchanged, Replaced };

// Stores o (and rebuilds class_closure). Same name and hash: Unchanged, nothing written.
// Same name, other content: Error(Conflict) unless replace. Runs in a Transaction.
OntologyStatus store_ontology(const Store& store, const Ontology& o, bool replace);

// Removes the ontology of that name (file name, or the path's file name); Error(NotFound).
void remove_ontology(const Store& store, std::string_view name);

struct OntologyInfo {
  std::string name, path, ingested_at;
  int64_t classes = 0, edges = 0, triples = 0;
};
std::vector<OntologyInfo> list_ontologies(const Store& store);

// The prefixes and triples of an episode's OWL log, written with the episode.
void store_episode_rdf(const Store& store, int64_t episode_id, const Prefixes& prefixes,
                       const std::vector<Triple>& triples);

// The namespace IRI an ingested file declares for prefix (the first ingested wins), else
// the well-known ones (SWI-Prolog's registered prefixes and KnowRob's: knowrob,
// knowrob_sim, knowrob_u, log, u_map); nullopt when none.
std::optional<std::string> namespace_of(const Store& store, std::string_view prefix);

// The local name of an IRI: after the last '#', else after the last '/'.
std::string_view iri_local_name(std::string_view iri);

}  // namespace placekb::db
