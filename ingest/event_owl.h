// The RobCoG OWL event log (RDF/XML, SPEC §1.2), parsed with raptor2.
//
// Mapping (it reads the triples, not the XML layout, so any RDF/XML serialisation works):
// - owl:Class / owl:*Property / owl:Ontology declarations are schema, not individuals.
// - An individual whose local name is timepoint_<seconds>, or that is typed
//   knowrob:TimePoint (USemLog: knowrob:Timepoint), is a time: it becomes the number in
//   its IRI, never an entity.
// - An individual is an event when it has knowrob:startTime or knowrob:endTime, or when
//   its type is a known event type (an experiment class, GraspingSomething,
//   PlacingSomething, TouchingSituation, SupportedBySituation, ContainerManipulation,
//   Opening.../Closing..., or any type ending in "Situation" or "Something"). Events need
//   both times; end >= start.
// - The (single) individual of an experiment class (db/experiment.h: UnrealExperiment,
//   USemLog's AmevaExperiment) gives the episode: its knowrob:experiment string is the
//   name (else the file's id), its times the episode's; it is also stored as an event of
//   its type, which the queries leave out of the episode's events.
// - Every other individual is an entity of its rdf:type class (local name; the full IRI
//   is kept). Its kind is guessed from the class name: a name starting with Island, Sink,
//   Fridge, Oven, Drawer, Table, Counter, Shelf, Cupboard, Cabinet, Dishwasher, Stove or
//   Kitchen, or ending in Area, Drawer, Counter, Countertop or Shelf is a surface;
//   ...Hand a hand; ...Camera a camera; anything else an object.
// - objectActedOn, performedBy, inContact, isSupported, isSupporting, taskContext and
//   subAction carry over (matched by local name, any namespace: knowrob_sim: in the 2016
//   logs, knowrob: in USemLog's). A participant that is not declared as an individual
//   becomes an entity of kind other whose class is its id's prefix, as for pose-stream
//   actors; in USemLog's ameva_log: namespace, whose ids are random, it is untyped and
//   stored as an untyped individual is: class owl:Thing (until a semantic map types it).
// - Every triple of the file is kept (placekb_rdf/3), those that map to nothing above
//   (USemLog's performedTask, performedInMap, inEpisode) included, and so are the file's
//   xmlns prefixes, except that a binding to USemLog's ameva_log namespace (its files
//   call it log:) is kept as ameva_log:, leaving log: to the 2016 logs (SPEC §12).
// Errors name the file and the line raptor2 reports, e.g. "u_0.owl: line 12: ...".
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "db/ontology.h"
#include "ingest/episode.h"

namespace placekb::ingest {

// An OWL file is an episode when it has an individual of an experiment class; without
// one, a file that declares classes (owl:Class, rdfs:subClassOf) is an ontology (its
// named classes, its named rdfs:subClassOf edges, prefixes and triples; content_hash is
// left to the caller); any other file is an episode as before (tests write fragments).
struct OwlDocument {
  std::optional<Episode> episode;
  std::optional<db::Ontology> ontology;
  bool has_experiment = false;
};
OwlDocument parse_owl(const std::string& path, std::string_view bytes, const std::string& id);

// Throws Error(InvalidInput) for malformed XML/RDF and for events without times.
Episode parse_event_owl(const std::string& path, std::string_view bytes, const std::string& id);

// The kind the OWL mapping gives an entity of this local class name.
std::string kind_for_class(std::string_view cls);

}  // namespace placekb::ingest
