#include "reasoner/query.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "db/experiment.h"

namespace placekb::reasoner {

std::string local_type_name(std::string_view type) {
  // A full IRI: the fragment, else the last path segment.
  if (auto hash = type.rfind('#'); hash != std::string_view::npos) {
    return std::string(type.substr(hash + 1));
  }
  if (type.find("://") != std::string_view::npos) {
    auto slash = type.rfind('/');
    return std::string(type.substr(slash + 1));
  }
  // A prefixed name 'knowrob:GraspingSomething'.
  if (auto colon = type.rfind(':'); colon != std::string_view::npos) {
    return std::string(type.substr(colon + 1));
  }
  return std::string(type);
}

std::string knowrob_twin(std::string_view iri) {
  static constexpr std::string_view kKnowrob = "http://knowrob.org/kb/knowrob.owl#";
  static constexpr std::string_view kKnowrobSim = "http://knowrob.org/kb/knowrob_sim.owl#";
  for (auto [from, to] : {std::pair{kKnowrob, kKnowrobSim}, std::pair{kKnowrobSim, kKnowrob}}) {
    if (iri.substr(0, from.size()) == from) {
      return std::string(to) + std::string(iri.substr(from.size()));
    }
  }
  return std::string(iri);
}

TypeRef::TypeRef(std::string_view text) : local(local_type_name(text)) {
  if (text.find("://") != std::string_view::npos) iri.assign(text);
}

// ---- Cursor -------------------------------------------------------------------------

void Cursor::Where::add(std::string_view cond, Value v) {
  sql += " AND ";
  sql += cond;
  values.push_back(std::move(v));
}

void Cursor::Where::add(std::string_view cond, std::initializer_list<Value> vs) {
  sql += " AND ";
  sql += cond;
  values.insert(values.end(), vs.begin(), vs.end());
}

void Cursor::Where::add_type(std::string_view iri_col, std::string_view local_col,
                             const TypeRef& t) {
  // Each IN (SELECT ...) is uncorrelated: SQLite builds it once per statement run, and
  // the two OR terms are each an index lookup (MULTI-INDEX OR on the IRI and class
  // indexes).
  if (!t.iri.empty()) {
    // The class and its twin (knowrob_twin; the same IRI twice when it has none).
    const std::string twin = knowrob_twin(t.iri);
    add(fmt::format("({0} IN (SELECT ? UNION ALL SELECT ? UNION ALL"
                    " SELECT sub FROM class_closure WHERE super IN (?, ?))"
                    " OR ({0} IS NULL AND {1} IN"
                    " (SELECT ? UNION ALL SELECT sub_local FROM class_closure"
                    " WHERE super IN (?, ?))))",
                    iri_col, local_col),
        {t.iri, twin, t.iri, twin, t.local, t.iri, twin});
  } else {
    add(fmt::format("({1} = ?"
                    " OR {0} IN (SELECT sub FROM class_closure WHERE super_local = ?)"
                    " OR ({0} IS NULL AND {1} IN"
                    " (SELECT sub_local FROM class_closure WHERE super_local = ?)))",
                    iri_col, local_col),
        {t.local, t.local, t.local});
  }
}

void Cursor::Where::add_episode(std::string_view ep_col, const std::string& name) {
  add(fmt::format("{} IN (SELECT id FROM episodes WHERE name = ? UNION ALL"
                  " SELECT episode_id FROM events WHERE name = ? AND type GLOB ?)",
                  ep_col),
      {name, name, std::string(db::kExperimentGlob)});
}

Cursor::Cursor(Session& s, const std::string& sql, const std::vector<Value>& values)
    : st_(s.acquire(sql)) {
  int i = 1;
  for (const auto& v : values) {
    if (const auto* str = std::get_if<std::string>(&v)) {
      st_->bind(i++, *str);
    } else {
      st_->bind(i++, std::get<double>(v));
    }
  }
}

// ---- episodes -----------------------------------------------------------------------

namespace {
Cursor::Where episode_where(const std::optional<std::string>& name,
                            const std::optional<std::string>& tag) {
  Cursor::Where w;
  if (name) w.add_episode("ep.id", *name);
  if (tag) w.add("ep.name = ?", *tag);
  return w;
}
}  // namespace

EpisodeCursor::EpisodeCursor(Session& s, const std::optional<std::string>& name,
                             const std::optional<std::string>& tag)
    : EpisodeCursor(s, episode_where(name, tag)) {}

EpisodeCursor::EpisodeCursor(Session& s, Where w)
    : Cursor(s,
             "SELECT ep.name,"
             " coalesce(ep.start_time, (SELECT min(e.start_time) FROM events e"
             "                          WHERE e.episode_id = ep.id)),"
             " coalesce(ep.end_time, (SELECT max(e.end_time) FROM events e"
             "                        WHERE e.episode_id = ep.id)),"
             " ep.id, ep.kitchen, ep.human, ep.context, ep.table_name FROM episodes ep WHERE 1" +
                 w.sql + " ORDER BY ep.id",
             w.values) {}

// ---- events -------------------------------------------------------------------------

namespace {
Cursor::Where event_where(const EventFilter& f) {
  Cursor::Where w;
  if (f.episode) w.add_episode("ev.episode_id", *f.episode);
  if (f.event) w.add("ev.name = ?", *f.event);
  if (f.type) w.add_type("ev.type_iri", "ev.type", *f.type);
  if (f.start) w.add("ev.start_time = ?", *f.start);
  if (f.end) w.add("ev.end_time = ?", *f.end);
  if (f.from) w.add("(ev.end_time IS NULL OR ev.end_time >= ?)", *f.from);
  if (f.to) w.add("ev.start_time <= ?", *f.to);
  if (!f.include_experiment) w.add("ev.type NOT GLOB ?", std::string(db::kExperimentGlob));
  if (f.with_task_context) w.sql += " AND ev.task_context IS NOT NULL";
  if (f.task_context) w.add("ev.task_context = ?", *f.task_context);
  return w;
}
}  // namespace

EventCursor::EventCursor(Session& s, const EventFilter& f) : EventCursor(s, event_where(f)) {}

EventCursor::EventCursor(Session& s, Where w)
    : Cursor(s,
             "SELECT ep.name, ev.name, ev.type, ev.start_time, ev.end_time, ev.pk, ev.task_context"
             " FROM events ev JOIN episodes ep ON ep.id = ev.episode_id WHERE 1" +
                 w.sql + " ORDER BY ev.episode_id, ev.start_time, ev.pk",
             w.values) {}

// ---- participants -------------------------------------------------------------------

std::string_view role_name(Role r) {
  switch (r) {
    case Role::ObjectActedOn:
      return "objectActedOn";
    case Role::PerformedBy:
      return "performedBy";
    case Role::InContact:
      return "inContact";
    case Role::IsSupported:
      return "isSupported";
    case Role::IsSupporting:
      return "isSupporting";
  }
  return "";
}

namespace {
Cursor::Where participant_where(const ParticipantFilter& f) {
  Cursor::Where w;
  w.add("p.role = ?", std::string(role_name(f.role)));
  if (f.episode) w.add_episode("ev.episode_id", *f.episode);
  if (f.event) w.add("ev.name = ?", *f.event);
  if (f.event_type) w.add_type("ev.type_iri", "ev.type", *f.event_type);
  if (f.entity) w.add("en.name = ?", *f.entity);
  if (f.entity_class) w.add_type("en.class_iri", "en.class", *f.entity_class);
  return w;
}
}  // namespace

namespace {
// With the event named, the same name in several episodes would repeat answers that
// a caller holding only names cannot tell apart: such queries are DISTINCT over the
// name columns (the episode column is then empty).
std::string participant_sql(const std::string& where, bool distinct, bool classes_only) {
  std::string sql =
      "SELECT ep.name AS e, ev.name AS v, en.name AS n, en.class AS c FROM event_participants p"
      " JOIN events ev ON ev.pk = p.event_pk JOIN entities en ON en.pk = p.entity_pk"
      " JOIN episodes ep ON ep.id = ev.episode_id WHERE 1" +
      where;
  if (distinct) {
    sql = std::string("SELECT DISTINCT '', v, ") + (classes_only ? "''" : "n") + ", c FROM (" +
          sql + ")";
  }
  return sql;
}
}  // namespace

ParticipantCursor::ParticipantCursor(Session& s, const ParticipantFilter& f)
    : Cursor(s,
             participant_sql(participant_where(f).sql, f.event.has_value() && !f.episode,
                             f.classes_only),
             participant_where(f).values) {}

// ---- contacts -----------------------------------------------------------------------

namespace {
Cursor::Where contact_where(const ContactFilter& f) {
  Cursor::Where w;
  if (f.episode) w.add_episode("ev.episode_id", *f.episode);
  if (f.event) w.add("ev.name = ?", *f.event);
  if (f.a) w.add("a.name = ?", *f.a);
  if (f.b) w.add("b.name = ?", *f.b);
  if (f.a_type) w.add_type("a.class_iri", "a.class", *f.a_type);
  if (f.b_type) w.add_type("b.class_iri", "b.class", *f.b_type);
  return w;
}
}  // namespace

ContactCursor::ContactCursor(Session& s, const ContactFilter& f)
    : ContactCursor(s, contact_where(f)) {}

ContactCursor::ContactCursor(Session& s, Where w)
    : Cursor(s,
             "SELECT ep.name, ev.name, a.name, b.name, ev.start_time, ev.end_time, a.class,"
             " b.class FROM event_participants pa"
             " JOIN event_participants pb ON pb.event_pk = pa.event_pk"
             "  AND pb.role = 'inContact' AND pb.ord <> pa.ord"
             " JOIN events ev ON ev.pk = pa.event_pk"
             " JOIN entities a ON a.pk = pa.entity_pk JOIN entities b ON b.pk = pb.entity_pk"
             " JOIN episodes ep ON ep.id = ev.episode_id"
             " WHERE pa.role = 'inContact'" +
                 w.sql + " ORDER BY ev.episode_id, ev.start_time, ev.pk, pa.ord, pb.ord",
             w.values) {}

// ---- supports -----------------------------------------------------------------------

namespace {
Cursor::Where support_where(const SupportFilter& f) {
  Cursor::Where w;
  if (f.episode) w.add_episode("ev.episode_id", *f.episode);
  if (f.object) w.add("o.name = ?", *f.object);
  if (f.surface) w.add("su.name = ?", *f.surface);
  if (f.start) w.add("ev.start_time = ?", *f.start);
  if (f.end) w.add("ev.end_time = ?", *f.end);
  return w;
}
}  // namespace

SupportCursor::SupportCursor(Session& s, const SupportFilter& f)
    : SupportCursor(s, support_where(f)) {}

SupportCursor::SupportCursor(Session& s, Where w)
    : Cursor(s,
             "SELECT ep.name, ev.name, o.name, su.name, ev.start_time, ev.end_time"
             " FROM event_participants po"
             " JOIN event_participants ps ON ps.event_pk = po.event_pk"
             "  AND ps.role = 'isSupporting'"
             " JOIN events ev ON ev.pk = po.event_pk"
             " JOIN entities o ON o.pk = po.entity_pk JOIN entities su ON su.pk = ps.entity_pk"
             " JOIN episodes ep ON ep.id = ev.episode_id"
             " WHERE po.role = 'isSupported'" +
                 w.sql + " ORDER BY ev.episode_id, ev.start_time, ev.pk",
             w.values) {}

// ---- types --------------------------------------------------------------------------

namespace {
Cursor::Where type_where(const TypeFilter& f, const char* table, const char* type_col) {
  Cursor::Where w;
  if (f.episode) w.add_episode(fmt::format("{}.episode_id", table), *f.episode);
  if (f.instance) w.add(fmt::format("{}.name = ?", table), *f.instance);
  if (f.type) {
    w.add_type(fmt::format("{}.{}_iri", table, type_col), fmt::format("{}.{}", table, type_col),
               *f.type);
  }
  return w;
}
}  // namespace

TypeCursor::TypeCursor(Session& s, const TypeFilter& f)
    : TypeCursor(s, type_where(f, "en", "class"), type_where(f, "ev", "type"), f.entities, f.events,
                 f.instance.has_value() && !f.episode) {}

namespace {
std::string type_sql(const std::string& ent_where, const std::string& ev_where, bool ent, bool ev,
                     bool distinct) {
  std::string a =
      "SELECT en.name AS i, en.class AS t, ep.name AS e FROM entities en"
      " JOIN episodes ep ON ep.id = en.episode_id WHERE 1" +
      ent_where;
  std::string b =
      "SELECT ev.name AS i, ev.type AS t, ep.name AS e FROM events ev"
      " JOIN episodes ep ON ep.id = ev.episode_id WHERE 1" +
      ev_where;
  std::string sql;
  if (ent && ev) {
    sql = a + " UNION ALL " + b;
  } else if (ent) {
    sql = a;
  } else if (ev) {
    sql = b;
  } else {
    return "SELECT NULL, NULL, NULL WHERE 0";
  }
  if (distinct) sql = "SELECT DISTINCT i, t, '' FROM (" + sql + ")";  // see participant_sql
  return sql;
}

std::vector<Cursor::Value> concat(std::vector<Cursor::Value> a, const std::vector<Cursor::Value>& b,
                                  bool with_a, bool with_b) {
  if (!with_a) a.clear();
  if (with_b) a.insert(a.end(), b.begin(), b.end());
  return a;
}
}  // namespace

TypeCursor::TypeCursor(Session& s, Where ent, Where ev, bool with_ent, bool with_ev, bool distinct)
    : Cursor(s, type_sql(ent.sql, ev.sql, with_ent, with_ev, distinct),
             concat(ent.values, ev.values, with_ent, with_ev)) {}

// ---- classes ------------------------------------------------------------------------

namespace {
// Class columns of class_closure matching t (sub or super side).
void class_match(Cursor::Where& w, const char* side, const TypeRef& t) {
  if (!t.iri.empty()) {
    w.add(fmt::format("{} = ?", side), t.iri);
  } else {
    w.add(fmt::format("{}_local = ?", side), t.local);
  }
}

std::string subclass_sql(const std::optional<TypeRef>& sub, const std::optional<TypeRef>& super,
                         std::vector<Cursor::Value>& values) {
  Cursor::Where w;
  if (sub) class_match(w, "sub", *sub);
  if (super) class_match(w, "super", *super);
  std::string closure = "SELECT sub_local, super_local FROM class_closure WHERE 1" + w.sql;
  values = w.values;
  if (sub && super) {
    // Reflexive: the same IRI, or the same local name where either is a plain name.
    const bool same = (!sub->iri.empty() && !super->iri.empty()) ? sub->iri == super->iri
                                                                 : sub->local == super->local;
    if (same) {
      values.clear();
      values.emplace_back(sub->local);
      values.emplace_back(super->local);
      return "SELECT ?, ?";
    }
    return closure + " LIMIT 1";
  }
  const TypeRef& given = sub ? *sub : *super;
  values.insert(values.begin(), {given.local, given.local});
  return "SELECT ?, ? UNION " + closure;
}
}  // namespace

SubclassCursor::SubclassCursor(Session& s, const std::optional<TypeRef>& sub,
                               const std::optional<TypeRef>& super)
    : Cursor(
          s,
          [&] {
            std::vector<Value> v;
            return subclass_sql(sub, super, v);
          }(),
          [&] {
            std::vector<Value> v;
            subclass_sql(sub, super, v);
            return v;
          }()) {}

// ---- triples ------------------------------------------------------------------------

namespace {
Cursor::Where triple_where(const TripleFilter& f) {
  Cursor::Where w;
  if (f.graph) {
    w.add(
        "(t.episode_id IN (SELECT id FROM episodes WHERE name = ?)"
        " OR t.ontology_id IN (SELECT id FROM ontologies WHERE name = ?))",
        {*f.graph, *f.graph});
  }
  if (f.s) w.add("t.s = ?", *f.s);
  if (f.p) w.add("t.p IN (?, ?)", {*f.p, knowrob_twin(*f.p)});
  if (f.o) {
    w.add("t.o = ?", *f.o);
    w.sql += f.o_is_resource ? " AND t.o_type IS NULL" : " AND t.o_type IS NOT NULL";
  }
  return w;
}
}  // namespace

TripleCursor::TripleCursor(Session& s, const TripleFilter& f)
    : TripleCursor(s, triple_where(f), !f.graph) {}

TripleCursor::TripleCursor(Session& s, Where w, bool distinct)
    : Cursor(s,
             distinct ? "SELECT DISTINCT '', t.s, t.p, t.o, t.o_type, t.o_lang FROM rdf_triples t"
                        " WHERE 1" +
                            w.sql
                      : "SELECT coalesce((SELECT name FROM episodes WHERE id = t.episode_id),"
                        " (SELECT name FROM ontologies WHERE id = t.ontology_id)),"
                        " t.s, t.p, t.o, t.o_type, t.o_lang FROM rdf_triples t WHERE 1" +
                            w.sql + " ORDER BY t.rowid",
             w.values) {}

// ---- poses --------------------------------------------------------------------------

PoseQuery::PoseQuery(const db::Store& store)
    : reader_(store),
      episode_(store.prepare("SELECT id FROM episodes WHERE name = ?")),
      entity_(store.prepare("SELECT pk FROM entities WHERE episode_id = ? AND name = ?")) {}

std::optional<int64_t> PoseQuery::episode_id(std::string_view episode) {
  episode_.bind(1, episode);
  std::optional<int64_t> id;
  if (episode_.step()) id = episode_.int64(0);
  episode_.reset();
  return id;
}

std::optional<int64_t> PoseQuery::entity_pk(int64_t episode_id, std::string_view actor) {
  entity_.bind(1, episode_id).bind(2, actor);
  std::optional<int64_t> pk;
  if (entity_.step()) pk = entity_.int64(0);
  entity_.reset();
  return pk;
}

std::vector<db::PoseSample> PoseQuery::trajectory(int64_t entity_pk, double start, double end,
                                                  double dt) {
  if (!(dt > 0)) throw Error(Error::Kind::InvalidArgument, "trajectory step must be positive");
  std::vector<db::PoseSample> out;
  if (!(end >= start)) return out;
  const double steps = std::floor((end - start) / dt + 1e-9);
  if (steps > 1e8) {
    throw Error(Error::Kind::InvalidArgument,
                fmt::format("trajectory of {} samples is too long; use a larger step", steps));
  }
  const auto n = static_cast<size_t>(steps) + 1;
  std::optional<db::PoseSample> cur = at(entity_pk, start);
  std::vector<db::PoseSample> samples = reader_.range(entity_pk, start, end + dt * 1e-9);
  size_t j = 0;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const double t = start + static_cast<double>(i) * dt;
    while (j < samples.size() && samples[j].t <= t) cur = samples[j++];
    if (!cur) continue;
    db::PoseSample s = *cur;
    s.t = t;
    out.push_back(s);
  }
  return out;
}

PoseQuery::Lookup PoseQuery::lookup(std::string_view episode, std::string_view actor) {
  const db::ChangeStamp stamp = reader_.stamp();
  if (have_last_ && stamp == last_stamp_ && episode == last_episode_ && actor == last_actor_) {
    return {true, last_pk_};
  }
  auto ep = episode_id(episode);
  if (!ep) return {};
  auto pk = entity_pk(*ep, actor);
  if (!pk) return {true, std::nullopt};
  last_episode_.assign(episode);
  last_actor_.assign(actor);
  last_pk_ = *pk;
  last_stamp_ = stamp;
  have_last_ = true;
  return {true, pk};
}

int64_t PoseQuery::resolve(std::string_view episode, std::string_view actor) {
  Lookup l = lookup(episode, actor);
  if (!l.episode_found) {
    throw Error(Error::Kind::NotFound, fmt::format("unknown episode '{}'", episode));
  }
  if (!l.pk) {
    throw Error(Error::Kind::NotFound,
                fmt::format("unknown actor '{}' in episode '{}'", actor, episode));
  }
  return *l.pk;
}

std::optional<db::PoseSample> PoseQuery::actor_pose(std::string_view episode,
                                                    std::string_view actor, double t) {
  return at(resolve(episode, actor), t);
}

std::vector<db::PoseSample> PoseQuery::actor_traj(std::string_view episode, std::string_view actor,
                                                  double start, double end, double dt) {
  return trajectory(resolve(episode, actor), start, end, dt);
}

}  // namespace placekb::reasoner
