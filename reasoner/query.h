// placekb::reasoner — KnowRob / knowrob_robcog style queries over the store (SPEC §6).
//
// Queries are lazy cursors: a cursor holds one prepared statement whose WHERE clause
// contains exactly the filters that were given (bound Prolog arguments become SQL
// parameters), and next() steps it one row at a time. The Prolog layer keeps a cursor
// in a nondeterministic predicate's foreign context and destroys it on cut.
//
// Statements come from the store's pool and go back to it when the cursor dies, so
// repeated queries do not re-prepare SQL. A Session belongs to one thread, like its
// db::Store; the store must outlive the session and its cursors.
//
// Names: episodes by episodes.name (u_0), events and entities by their log names
// (GraspingSomething_n58J, Bowl_2Ngr); types by local name (GraspingSomething), see
// local_type_name(). Names are unique within an episode; a name that occurs in two
// episodes gives one row per episode.
//
// Accessors returning string_view are valid until the next call of next().
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "db/poses.h"
#include "db/store.h"

namespace placekb::reasoner {

// The local name of a type given as 'GraspingSomething', 'knowrob:GraspingSomething'
// or a full IRI ('http://knowrob.org/kb/knowrob.owl#GraspingSomething', or '.../X'
// without a fragment): what events.type and entities.class hold.
std::string local_type_name(std::string_view type);

// The one other IRI that names the same class or property, or iri itself: the 2016 logs
// put their event classes and properties in knowrob_sim:, USemLog's (SPEC §12) in
// knowrob:, and a query naming either matches both (knowrob:TouchingSituation ~
// knowrob_sim:TouchingSituation, knowrob:inContact ~ knowrob_sim:inContact).
std::string knowrob_twin(std::string_view iri);

// A bound type argument (SPEC §9). With an IRI (a prefixed name expanded by the caller,
// or a full IRI) it matches exactly that class, and with only a local name (a plain atom)
// every class of that local name; either way also every class below it in the stored
// ontologies (class_closure), as rdfs_individual_of/2 does. An IRI matches its
// knowrob_twin too. Namespace-less stored types
// (JSON, CSV) match by local name whatever the IRI's namespace, and count as every
// ontology class of their local name (SPEC §1.2).
struct TypeRef {
  std::string iri;    // empty for a plain local name
  std::string local;  // always set
  TypeRef() = default;
  // From C++ text: a full IRI ("://") is an IRI, anything else its local name
  // (local_type_name), so 'knowrob:Bowl' is the plain Bowl here; the Prolog layer
  // expands prefixes itself.
  TypeRef(std::string_view text);  // NOLINT(google-explicit-constructor)
  TypeRef(const char* text) : TypeRef(std::string_view(text)) {}
  TypeRef(const std::string& text) : TypeRef(std::string_view(text)) {}
  static TypeRef of(std::string iri, std::string local) {
    TypeRef t;
    t.iri = std::move(iri);
    t.local = std::move(local);
    return t;
  }
};

// The cursors' view of one connection: their statements come from the store's pool
// (db::Store::cached), which allows several leases of one SQL at once (nested cursors).
class Session {
 public:
  explicit Session(const db::Store& store) : store_(&store) {}
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const db::Store& store() const { return *store_; }
  using Lease = db::Store::Lease;
  Lease acquire(const std::string& sql) { return store_->cached(sql); }
  // Idle statements in the store's pool (those of every user of the store).
  size_t pooled_statements() const { return store_->pooled_statements(); }

 private:
  const db::Store* store_;
};

// Shared machinery: a statement plus the filter values bound into it.
class Cursor {
 public:
  virtual ~Cursor() = default;
  Cursor(const Cursor&) = delete;
  Cursor& operator=(const Cursor&) = delete;
  // Steps to the next row; false when there is none.
  bool next() { return st_->step(); }

  // A WHERE-clause fragment and the values for its placeholders.
  using Value = std::variant<std::string, double>;
  struct Where {
    std::string sql;
    std::vector<Value> values;
    void add(std::string_view cond, Value v);  // " AND cond" with one '?' placeholder
    void add(std::string_view cond, std::initializer_list<Value> vs);  // one '?' per value
    // " AND the type in (iri_col, local_col) is t or a subclass of it" (TypeRef).
    void add_type(std::string_view iri_col, std::string_view local_col, const TypeRef& t);
    // " AND the episode ep_col (an episodes.id) is named name": the episode's name (u_0)
    // or the local name of its experiment individual (UnrealExperiment_xRyo; any class
    // db::is_experiment_class names).
    void add_episode(std::string_view ep_col, const std::string& name);
  };

 protected:
  Cursor(Session& s, const std::string& sql, const std::vector<Value>& values);
  db::Statement& st() { return *st_; }
  const db::Statement& st() const { return const_cast<Cursor*>(this)->st(); }

 private:
  Session::Lease st_;
};

// ep_inst/1, ep_start_end_time/3. Start/end are the episode's, else its events' extent.
class EpisodeCursor : public Cursor {
 public:
  // name: the episode's name or its experiment individual's (Where::add_episode); tag:
  // the episode's name only (ep_tag/2).
  explicit EpisodeCursor(Session& s, const std::optional<std::string>& name = {},
                         const std::optional<std::string>& tag = {});
  std::string_view name() const { return st().text_view(0); }
  std::optional<double> start() const { return st().opt_real(1); }
  std::optional<double> end() const { return st().opt_real(2); }
  int64_t id() const { return st().int64(3); }
  // The episode's key (SPEC §4): kitchen, human, context, table.
  std::string_view kitchen() const { return st().text_view(4); }
  std::string_view human() const { return st().text_view(5); }
  std::string_view context() const { return st().text_view(6); }
  std::string_view table() const { return st().text_view(7); }

 private:
  EpisodeCursor(Session& s, Where w);
};

struct EventFilter {
  std::optional<std::string> episode{}, event{};
  std::optional<TypeRef> type{};
  std::optional<double> start{}, end{};  // exact times
  // Only events overlapping [from, to] (closed; a NULL end is open-ended).
  std::optional<double> from{}, to{};
  // RobCoG OWL logs type the episode itself (knowrob:UnrealExperiment, USemLog's
  // knowrob:AmevaExperiment: db/experiment.h), and ingest stores that individual as an
  // event; it is the episode, not an event in it, so it is left out unless asked for
  // (knowrob_robcog's u_occurs lists subActions only).
  bool include_experiment = false;
  bool with_task_context = false;  // only events that have one (u_task_context/2)
  std::optional<std::string> task_context{};
};

// u_occurs/4,5 and event_type/2: events in (episode, start time) order.
class EventCursor : public Cursor {
 public:
  explicit EventCursor(Session& s, const EventFilter& f = {});
  std::string_view episode() const { return st().text_view(0); }
  std::string_view name() const { return st().text_view(1); }
  std::string_view type() const { return st().text_view(2); }
  std::optional<double> start() const { return st().opt_real(3); }
  std::optional<double> end() const { return st().opt_real(4); }
  int64_t pk() const { return st().int64(5); }
  std::string_view task_context() const { return st().text_view(6); }

 private:
  EventCursor(Session& s, Where w);
};

enum class Role { ObjectActedOn, PerformedBy, InContact, IsSupported, IsSupporting };
std::string_view role_name(Role r);  // as stored: "objectActedOn", ...

struct ParticipantFilter {
  Role role = Role::ObjectActedOn;
  std::optional<std::string> episode{}, event{};
  std::optional<TypeRef> event_type{};
  std::optional<std::string> entity{};
  std::optional<TypeRef> entity_class{};
  // Only event and entity_class matter to the caller (acted_on/2): with the event
  // named, answers are distinct over those two, and entity() is empty.
  bool classes_only = false;  // any form local_type_name() accepts
};

// object_acted_on/2, acted_on/2 (entity_class), performed_by/2. With the event named
// but no episode, answers are distinct (episode() is then empty): a name shared by two
// episodes gives each answer once.
class ParticipantCursor : public Cursor {
 public:
  explicit ParticipantCursor(Session& s, const ParticipantFilter& f);
  std::string_view episode() const { return st().text_view(0); }
  std::string_view event() const { return st().text_view(1); }
  std::string_view entity() const { return st().text_view(2); }
  std::string_view entity_class() const { return st().text_view(3); }
};

struct ContactFilter {
  std::optional<std::string> episode{}, event{}, a{}, b{};
  std::optional<TypeRef> a_type{}, b_type{};  // the classes of a and b (in_contact/3)
};

// objects_in_contact/3 and in_contact/3: inContact is symmetric, so each pair of an
// event's inContact participants appears in both orders (A, B) and (B, A).
class ContactCursor : public Cursor {
 public:
  explicit ContactCursor(Session& s, const ContactFilter& f = {});
  std::string_view episode() const { return st().text_view(0); }
  std::string_view event() const { return st().text_view(1); }
  std::string_view a() const { return st().text_view(2); }
  std::string_view b() const { return st().text_view(3); }
  std::optional<double> start() const { return st().opt_real(4); }
  std::optional<double> end() const { return st().opt_real(5); }
  std::string_view a_class() const { return st().text_view(6); }
  std::string_view b_class() const { return st().text_view(7); }

 private:
  ContactCursor(Session& s, Where w);
};

struct SupportFilter {
  std::optional<std::string> episode{}, object{}, surface{};
  std::optional<double> start{}, end{};  // exact times
};

// supported_by/4: the isSupported / isSupporting pairs of events and their interval.
class SupportCursor : public Cursor {
 public:
  explicit SupportCursor(Session& s, const SupportFilter& f = {});
  std::string_view episode() const { return st().text_view(0); }
  std::string_view event() const { return st().text_view(1); }
  std::string_view object() const { return st().text_view(2); }
  std::string_view surface() const { return st().text_view(3); }
  std::optional<double> start() const { return st().opt_real(4); }
  std::optional<double> end() const { return st().opt_real(5); }

 private:
  SupportCursor(Session& s, Where w);
};

struct TypeFilter {
  std::optional<std::string> episode{}, instance{};
  std::optional<TypeRef> type{};
  bool entities = true, events = true;
};

// obj_type/2: entities with their class, then events with their type. With the
// instance named but no episode, answers are distinct (episode() is then empty).
class TypeCursor : public Cursor {
 public:
  explicit TypeCursor(Session& s, const TypeFilter& f = {});
  std::string_view instance() const { return st().text_view(0); }
  std::string_view type() const { return st().text_view(1); }
  std::string_view episode() const { return st().text_view(2); }

 private:
  TypeCursor(Session& s, Where entities, Where events, bool with_entities, bool with_events,
             bool distinct);
};

// owl_subclass_of/2 over the stored ontologies: reflexive and transitive over named
// rdfs:subClassOf. At least one of sub and super is given; answers are local names,
// distinct. With both given: one row when sub is super or below it.
class SubclassCursor : public Cursor {
 public:
  SubclassCursor(Session& s, const std::optional<TypeRef>& sub,
                 const std::optional<TypeRef>& super);
  std::string_view sub() const { return st().text_view(0); }
  std::string_view super() const { return st().text_view(1); }
};

struct TripleFilter {
  std::optional<std::string> graph{};  // an episode name or an ontology's file name
  std::optional<std::string> s{}, p{}, o{};
  bool o_is_resource = false;  // o names an IRI or blank node (not a literal's text)
};

// placekb_rdf/3: the stored triples of the ingested OWL files; a property p matches its
// knowrob_twin too (and the answer's p() is the stored one). Without a graph the
// answers are distinct over (s, p, o) (a triple in several files is one answer, as in
// rdf_has/3); graph() is then empty.
class TripleCursor : public Cursor {
 public:
  TripleCursor(Session& s, const TripleFilter& f);
  std::string_view graph() const { return st().text_view(0); }
  std::string_view s() const { return st().text_view(1); }
  std::string_view p() const { return st().text_view(2); }
  std::string_view o() const { return st().text_view(3); }
  bool literal() const { return !st().is_null(4); }
  std::string_view o_type() const { return st().text_view(4); }
  std::string_view o_lang() const { return st().text_view(5); }

 private:
  TripleCursor(Session& s, Where w, bool distinct);
};

// actor_pose / actor_traj by name: resolves (episode, actor) to an entity pk and reads
// its samples through one db::PoseReader (the one implementation of the lookup, with its
// chunk directory cache and blob handle). Keeps its statements and the last actor
// resolved, so keep one PoseQuery per thread for many calls.
class PoseQuery {
 public:
  explicit PoseQuery(const db::Store& store);
  PoseQuery(const PoseQuery&) = delete;
  PoseQuery& operator=(const PoseQuery&) = delete;
  std::optional<int64_t> episode_id(std::string_view episode);
  std::optional<int64_t> entity_pk(int64_t episode_id, std::string_view actor);
  // The latest sample at or before t: db::PoseReader::at.
  std::optional<db::PoseSample> at(int64_t entity_pk, double t) { return reader_.at(entity_pk, t); }
  // Closes the reader's blob handle, which (like any open statement) keeps the
  // connection's read transaction open. Call before writing or to let go of a snapshot.
  void release() noexcept { reader_.release(); }
  // One sample per t_i = start + i*dt (i = 0, 1, ... while t_i <= end, with a relative
  // tolerance of 1e-9 dt), each the latest sample at or before t_i, with t set to t_i.
  // Times before the actor's first sample are left out. REQUIRES: dt > 0.
  std::vector<db::PoseSample> trajectory(int64_t entity_pk, double start, double end, double dt);

  // Resolves an actor by name (cached, see below).
  struct Lookup {
    bool episode_found = false;
    std::optional<int64_t> pk;  // set when both episode and actor exist
  };
  Lookup lookup(std::string_view episode, std::string_view actor);

  // By name: Error(NotFound) for an unknown episode or actor (the message says which).
  std::optional<db::PoseSample> actor_pose(std::string_view episode, std::string_view actor,
                                           double t);
  std::vector<db::PoseSample> actor_traj(std::string_view episode, std::string_view actor,
                                         double start, double end, double dt);

 private:
  int64_t resolve(std::string_view episode, std::string_view actor);
  db::PoseReader reader_;
  db::Statement episode_;
  db::Statement entity_;
  // Cache of the last resolved (episode, actor), valid while the reader's stamp is
  // unchanged: a replace-ingest changes pks under the same names.
  std::string last_episode_, last_actor_;
  int64_t last_pk_ = 0;
  db::ChangeStamp last_stamp_;
  bool have_last_ = false;
};

}  // namespace placekb::reasoner
