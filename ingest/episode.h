// The in-memory form of one parsed event log, as the parsers hand it to the writer.
//
// Parsers (event_json, event_owl) fill an Episode from one file and validate it: every
// participant and sub-action names a declared entity or event, ids are unique, times are
// finite and end >= start. The writer then only maps names to row ids.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/ontology.h"

namespace placekb::ingest {

struct Entity {
  std::string name;       // the log's id, e.g. Cup_80jZ
  std::string cls;        // local class name
  std::string class_iri;  // full class IRI, or empty
  std::string kind = "object";
  std::optional<std::array<double, 7>> pose;  // x y z qx qy qz qw
  std::optional<std::array<double, 3>> size;  // sx sy sz
};

struct Participant {
  std::string role;  // objectActedOn, performedBy, inContact, isSupported, isSupporting
  std::string entity;
};

struct Event {
  std::string name;
  std::string type;      // local type name
  std::string type_iri;  // full IRI, or empty
  double start = 0, end = 0;
  std::optional<std::string> task_context;
  std::vector<Participant> participants;  // in log order; ord counts within a role
};

struct Episode {
  std::string id;    // file id (EventData_<id>.json ...)
  std::string name;  // episode field / knowrob:experiment / id
  std::optional<std::string> kitchen, human, context, table;  // as the log gives them
  std::optional<double> start, end;
  std::vector<Entity> entities;
  std::vector<Event> events;
  std::vector<std::pair<std::string, std::string>> sub_actions;  // parent, child
  // OWL logs: the file's xmlns prefixes and every triple (placekb_rdf/3).
  db::Prefixes prefixes;
  std::vector<db::Triple> triples;
};

// The class of an entity that only the pose stream names: the id's prefix before the
// last '_' (SPEC §1.3), or the whole id when it has none.
inline std::string class_from_id(std::string_view id) {
  auto p = id.rfind('_');
  return std::string(p == std::string_view::npos || p == 0 ? id : id.substr(0, p));
}

// One past the last byte of the longest valid UTF-8 prefix of s (== s.size() when valid).
size_t utf8_valid_prefix(std::string_view s);

// "line L" of byte offset off in text (1-based).
size_t line_of(std::string_view text, size_t off);

}  // namespace placekb::ingest
