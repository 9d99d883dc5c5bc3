#include "ingest/event_owl.h"

#include <fmt/format.h>
#include <raptor2/raptor2.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "base/dynlib.h"
#include "base/error.h"
#include "db/experiment.h"

namespace placekb::ingest {
namespace {

// raptor2 is loaded on first use (base/dynlib.h): `placekb learn` and the Prolog layer
// should not map curl, gnutls and libxslt, which come with it, to start up.
#define PLACEKB_RAPTOR_FUNCTIONS(X)      \
  X(raptor_free_memory)                  \
  X(raptor_free_parser)                  \
  X(raptor_free_uri)                     \
  X(raptor_free_world)                   \
  X(raptor_namespace_get_prefix)         \
  X(raptor_namespace_get_uri)            \
  X(raptor_new_parser)                   \
  X(raptor_new_uri)                      \
  X(raptor_new_world_internal)           \
  X(raptor_parser_get_locator)           \
  X(raptor_parser_parse_chunk)           \
  X(raptor_parser_parse_start)           \
  X(raptor_parser_set_namespace_handler) \
  X(raptor_parser_set_option)            \
  X(raptor_parser_set_statement_handler) \
  X(raptor_uri_as_counted_string)        \
  X(raptor_uri_filename_to_uri_string)   \
  X(raptor_world_open)                   \
  X(raptor_world_set_log_handler)
PLACEKB_DYNLIB_API(RaptorApi, "libraptor2.so.0", "reading OWL event logs", PLACEKB_RAPTOR_FUNCTIONS)
const RaptorApi& raptor() {
  return RaptorApi_load();
}

constexpr std::string_view kRdf = "http://www.w3.org/1999/02/22-rdf-syntax-ns#";
constexpr std::string_view kRdfs = "http://www.w3.org/2000/01/rdf-schema#";
constexpr std::string_view kOwl = "http://www.w3.org/2002/07/owl#";
// USemLog's individuals (SPEC §12). Their ids are random (2Spo7VY_TUqrog7CO9eaYg), so
// unlike the 2016 logs' Cup_80jZ they say nothing of the class.
constexpr std::string_view kAmevaLog = "http://knowrob.org/kb/ameva_log.owl#";

bool starts_with(std::string_view s, std::string_view p) {
  return s.substr(0, p.size()) == p;
}
bool ends_with(std::string_view s, std::string_view p) {
  return s.size() >= p.size() && s.substr(s.size() - p.size()) == p;
}

std::string_view local_name(std::string_view iri) {
  auto p = iri.find_last_of("#/");
  return p == std::string_view::npos ? iri : iri.substr(p + 1);
}

bool is_event_type(std::string_view t) {
  // USemLog's event classes (SPEC §12) end in Situation or Something too, except
  // ContainerManipulation.
  static const std::unordered_set<std::string_view> known = {
      "GraspingSomething", "PlacingSomething",  "TouchingSituation",    "SupportedBySituation",
      "ContactSituation",  "KitchenEpisode",    "ParticleTranslation",  "PouringSomething",
      "SlicingSomething",  "FlippingSomething", "ContainerManipulation"};
  return db::is_experiment_class(t) || known.count(t) || ends_with(t, "Situation") ||
         ends_with(t, "Something") || starts_with(t, "Opening") || starts_with(t, "Closing");
}

struct Time {
  std::string iri;  // or the literal's text
  int line = 0;
};

struct Subject {
  std::string iri;
  int line = 0;
  bool schema = false;
  std::vector<std::string> types;  // full IRIs, without owl:NamedIndividual
  std::optional<Time> start, end;
  struct Part {
    std::string role, iri;
    int line;
  };
  std::vector<Part> parts;
  std::optional<std::string> task_context;
  std::vector<std::pair<std::string, int>> sub_actions;
  std::optional<std::string> experiment;
  bool is_class = false;  // typed owl:Class / rdfs:Class or subject of rdfs:subClassOf
};

struct Collector {
  raptor_parser* parser = nullptr;
  std::vector<Subject> subjects;
  std::unordered_map<std::string, size_t> index;
  size_t statements = 0;
  std::vector<db::Triple> triples;
  db::Prefixes prefixes;
  std::vector<std::pair<std::string, std::string>> subclass_edges;  // named only
  std::optional<std::pair<int, std::string>> error;                 // line, message
  std::exception_ptr failure;

  int line() const {
    raptor_locator* loc = parser ? raptor().raptor_parser_get_locator(parser) : nullptr;
    return loc ? loc->line : 0;
  }
  Subject& subject(const std::string& iri) {
    auto [it, fresh] = index.emplace(iri, subjects.size());
    if (fresh) {
      subjects.push_back({});
      subjects.back().iri = iri;
      subjects.back().line = line();
    }
    return subjects[it->second];
  }
};

std::string term_text(const raptor_term* t) {
  if (!t) return {};
  switch (t->type) {
    case RAPTOR_TERM_TYPE_URI: {
      size_t n = 0;
      const unsigned char* s = raptor().raptor_uri_as_counted_string(t->value.uri, &n);
      return std::string(reinterpret_cast<const char*>(s), n);
    }
    case RAPTOR_TERM_TYPE_LITERAL:
      return std::string(reinterpret_cast<const char*>(t->value.literal.string),
                         t->value.literal.string_len);
    case RAPTOR_TERM_TYPE_BLANK:
      return "_:" + std::string(reinterpret_cast<const char*>(t->value.blank.string),
                                t->value.blank.string_len);
    default:
      return {};
  }
}

void on_statement(void* user, raptor_statement* st) {
  auto* c = static_cast<Collector*>(user);
  if (c->failure) return;
  try {
    ++c->statements;
    std::string s = term_text(st->subject), p = term_text(st->predicate), o = term_text(st->object);
    {
      db::Triple t{s, p, o, std::nullopt, {}};
      if (st->object && st->object->type == RAPTOR_TERM_TYPE_LITERAL) {
        const auto& lit = st->object->value.literal;
        t.o_type = "";
        if (lit.datatype) {
          size_t n = 0;
          const unsigned char* d = raptor().raptor_uri_as_counted_string(lit.datatype, &n);
          t.o_type->assign(reinterpret_cast<const char*>(d), n);
        }
        if (lit.language) {
          t.o_lang.assign(reinterpret_cast<const char*>(lit.language), lit.language_len);
        }
      }
      c->triples.push_back(std::move(t));
    }
    std::string_view pl = local_name(p);
    if (p == std::string(kRdfs) + "subClassOf") {
      if (!starts_with(s, "_:")) {
        c->subject(s).is_class = true;
        if (!starts_with(o, "_:")) c->subclass_edges.emplace_back(s, o);
      }
      return;
    }
    if (p == std::string(kRdf) + "type") {
      Subject& sub = c->subject(s);
      if (o == std::string(kOwl) + "NamedIndividual") return;
      if (starts_with(o, kOwl) || starts_with(o, kRdfs) || starts_with(o, kRdf)) {
        sub.schema = true;  // owl:Class, owl:ObjectProperty, owl:Ontology, rdf:Property...
        if (o == std::string(kOwl) + "Class" || o == std::string(kRdfs) + "Class") {
          sub.is_class = !starts_with(s, "_:");
        }
        return;
      }
      sub.types.push_back(o);
      return;
    }
    if (starts_with(p, kOwl) || starts_with(p, kRdfs) || starts_with(p, kRdf)) return;
    if (pl == "startTime" || pl == "endTime") {
      Subject& sub = c->subject(s);
      (pl == "startTime" ? sub.start : sub.end) = Time{o, c->line()};
    } else if (pl == "objectActedOn" || pl == "performedBy" || pl == "inContact" ||
               pl == "isSupported" || pl == "isSupporting") {
      c->subject(s).parts.push_back({std::string(pl), o, c->line()});
    } else if (pl == "taskContext") {
      c->subject(s).task_context =
          st->object->type == RAPTOR_TERM_TYPE_URI ? std::string(local_name(o)) : o;
    } else if (pl == "subAction") {
      c->subject(s).sub_actions.emplace_back(o, c->line());
    } else if (pl == "experiment") {
      c->subject(s).experiment = o;
    }
  } catch (...) {
    c->failure = std::current_exception();
  }
}

void on_namespace(void* user, raptor_namespace* ns) {
  auto* c = static_cast<Collector*>(user);
  if (c->failure) return;
  try {
    const unsigned char* prefix = raptor().raptor_namespace_get_prefix(ns);
    raptor_uri* uri = raptor().raptor_namespace_get_uri(ns);
    if (!prefix || !uri) return;
    size_t n = 0;
    const unsigned char* u = raptor().raptor_uri_as_counted_string(uri, &n);
    c->prefixes.emplace_back(reinterpret_cast<const char*>(prefix),
                             std::string(reinterpret_cast<const char*>(u), n));
  } catch (...) {
    c->failure = std::current_exception();
  }
}

void on_log(void* user, raptor_log_message* m) {
  auto* c = static_cast<Collector*>(user);
  if (m->level < RAPTOR_LOG_LEVEL_ERROR || c->error) return;
  try {
    int line = m->locator ? m->locator->line : 0;
    std::string text = m->text ? m->text : "unknown error";
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    c->error = std::make_pair(line, std::move(text));
  } catch (...) {
    c->failure = std::current_exception();
  }
}

struct WorldDeleter {
  void operator()(raptor_world* w) const { raptor().raptor_free_world(w); }
};
struct ParserDeleter {
  void operator()(raptor_parser* p) const { raptor().raptor_free_parser(p); }
};
struct UriDeleter {
  void operator()(raptor_uri* u) const { raptor().raptor_free_uri(u); }
};

// libxml2 (under raptor2) keeps global state; OWL logs are small, so one at a time.
std::mutex raptor_mutex;

}  // namespace

std::string kind_for_class(std::string_view cls) {
  static const std::string_view starts[] = {
      "Island", "Sink",     "Fridge",  "Oven",       "Drawer", "Table",  "Counter",
      "Shelf",  "Cupboard", "Cabinet", "Dishwasher", "Stove",  "Kitchen"};
  static const std::string_view ends[] = {"Area", "Drawer", "Counter", "Countertop", "Shelf"};
  if (ends_with(cls, "Hand")) return "hand";
  if (cls.find("Camera") != std::string_view::npos) return "camera";
  for (auto s : starts) {
    if (starts_with(cls, s)) return "surface";
  }
  for (auto e : ends) {
    if (ends_with(cls, e)) return "surface";
  }
  return "object";
}

OwlDocument parse_owl(const std::string& path, std::string_view bytes, const std::string& id) {
  auto fail = [&](int line, const std::string& what) -> void {
    throw Error(Error::Kind::InvalidInput, line > 0
                                               ? fmt::format("{}: line {}: {}", path, line, what)
                                               : fmt::format("{}: {}", path, what));
  };
  if (bytes.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    fail(1, "empty file (expected an RDF/XML event log)");
  }

  Collector c;
  {
    std::lock_guard lock(raptor_mutex);
    std::unique_ptr<raptor_world, WorldDeleter> world(
        raptor().raptor_new_world_internal(RAPTOR_VERSION));
    if (!world) throw Error(Error::Kind::Internal, "raptor_new_world failed");
    raptor().raptor_world_set_log_handler(world.get(), &c, &on_log);
    if (raptor().raptor_world_open(world.get()) != 0)
      throw Error(Error::Kind::Internal, "raptor_world_open failed");
    std::unique_ptr<raptor_parser, ParserDeleter> parser(
        raptor().raptor_new_parser(world.get(), "rdfxml"));
    if (!parser) throw Error(Error::Kind::Internal, "raptor2 has no rdfxml parser");
    raptor().raptor_parser_set_option(parser.get(), RAPTOR_OPTION_NO_NET, nullptr, 1);
    raptor().raptor_parser_set_option(parser.get(), RAPTOR_OPTION_NO_FILE, nullptr, 1);
    c.parser = parser.get();
    raptor().raptor_parser_set_statement_handler(parser.get(), &c, &on_statement);
    raptor().raptor_parser_set_namespace_handler(parser.get(), &c, &on_namespace);
    std::error_code ec;
    auto abs = std::filesystem::absolute(path, ec);
    unsigned char* base_str = raptor().raptor_uri_filename_to_uri_string(abs.string().c_str());
    std::unique_ptr<raptor_uri, UriDeleter> base(raptor().raptor_new_uri(world.get(), base_str));
    raptor().raptor_free_memory(base_str);
    if (!base) throw Error(Error::Kind::Internal, "raptor_new_uri failed");
    int rc = raptor().raptor_parser_parse_start(parser.get(), base.get());
    // Fed line by line: libxml2 does not always give a line with its error, but the line
    // being fed when the first error appears is where it was found.
    int fed_line = 0;
    auto note_line = [&] {
      if (c.error && c.error->first <= 0) c.error->first = std::max(fed_line, 1);
    };
    for (size_t pos = 0; rc == 0 && pos < bytes.size() && !c.error;) {
      size_t nl = bytes.find('\n', pos);
      size_t end = nl == std::string_view::npos ? bytes.size() : nl + 1;
      ++fed_line;
      rc = raptor().raptor_parser_parse_chunk(
          parser.get(), reinterpret_cast<const unsigned char*>(bytes.data() + pos), end - pos, 0);
      note_line();
      pos = end;
    }
    if (rc == 0 && !c.error) {
      rc = raptor().raptor_parser_parse_chunk(parser.get(), nullptr, 0, 1);
      note_line();
    }
    c.parser = nullptr;
    if (c.failure) std::rethrow_exception(c.failure);
    if (c.error)
      fail(c.error->first, fmt::format("{} (expected well-formed RDF/XML)", c.error->second));
    if (rc != 0) fail(0, "cannot parse as RDF/XML");
  }
  if (c.statements == 0) fail(0, "no RDF statements (expected an RDF/XML event log)");

  OwlDocument doc;
  // An experiment individual makes an episode; without one, declared classes make an
  // ontology (SPEC §1.2); an episode's own class declarations (USemLog declares its event
  // classes) leave it an episode. A class declaration of an experiment class is not an
  // individual.
  bool has_experiment = false, declares_classes = false;
  for (const Subject& s : c.subjects) {
    declares_classes = declares_classes || s.is_class;
    if (s.schema || s.is_class) continue;
    for (const auto& t : s.types)
      has_experiment = has_experiment || db::is_experiment_class(local_name(t));
  }
  doc.has_experiment = has_experiment;
  if (!has_experiment && declares_classes) {
    db::Ontology o;
    o.name = std::filesystem::path(path).filename().string();
    o.path = path;
    for (const Subject& s : c.subjects) {
      if (s.is_class) o.classes.push_back(s.iri);
    }
    o.edges = std::move(c.subclass_edges);
    o.prefixes = std::move(c.prefixes);
    o.triples = std::move(c.triples);
    doc.ontology = std::move(o);
    return doc;
  }
  doc.episode.emplace();
  Episode& ep = *doc.episode;
  ep.prefixes = std::move(c.prefixes);
  // USemLog binds log: to its ameva_log namespace; SPEC §12 keeps log: the 2016 logs'
  // (whichever file came first) and calls this one ameva_log:.
  for (auto& [prefix, iri] : ep.prefixes) {
    if (iri == kAmevaLog) prefix = "ameva_log";
  }
  ep.triples = std::move(c.triples);
  ep.id = id;
  ep.name = id;
  auto is_time = [](const Subject& s) {
    if (starts_with(local_name(s.iri), "timepoint_")) return true;
    for (const auto& t : s.types) {
      // knowrob:TimePoint in the 2016 logs, knowrob:Timepoint in USemLog's.
      if (local_name(t) == "TimePoint" || local_name(t) == "Timepoint") return true;
    }
    return false;
  };
  auto parse_time = [&](const Subject& s, const std::optional<Time>& t, std::string_view prop) {
    if (!t) {
      fail(s.line, fmt::format("event '{}' has no knowrob:{} (expected a log:timepoint_<seconds>)",
                               local_name(s.iri), prop));
    }
    std::string_view v = local_name(t->iri);
    if (starts_with(v, "timepoint_")) v.remove_prefix(10);
    double d = 0;
    auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), d);
    if (ec != std::errc() || end != v.data() + v.size() || !std::isfinite(d)) {
      fail(t->line, fmt::format("knowrob:{} of '{}' is '{}' (expected log:timepoint_<seconds>)",
                                prop, local_name(s.iri), t->iri));
    }
    return d;
  };

  std::unordered_map<std::string, size_t> entity_of;        // IRI -> index in ep.entities
  std::unordered_map<std::string, size_t> event_of;         // IRI -> index in ep.events
  std::unordered_map<std::string, std::string> name_owner;  // local name -> IRI
  auto claim = [&](const std::string& iri, int line) {
    std::string name(local_name(iri));
    auto [it, fresh] = name_owner.emplace(name, iri);
    if (!fresh && it->second != iri) {
      fail(line, fmt::format("duplicate id '{}' ({} and {})", name, it->second, iri));
    }
    return name;
  };
  const Subject* experiment = nullptr;
  for (const Subject& s : c.subjects) {
    if (s.schema || s.is_class || is_time(s)) continue;
    std::string type = s.types.empty() ? std::string(kOwl) + "Thing" : s.types.front();
    std::string_view tl = local_name(type);
    bool event = s.start || s.end || is_event_type(tl);
    if (!event && s.types.empty() && s.parts.empty() && s.sub_actions.empty()) {
      continue;  // only mentioned, never described (e.g. an owl:imports target)
    }
    if (!event) {
      Entity en;
      en.name = claim(s.iri, s.line);
      en.cls = std::string(tl);
      en.class_iri = type;
      en.kind = kind_for_class(en.cls);
      entity_of.emplace(s.iri, ep.entities.size());
      ep.entities.push_back(std::move(en));
      continue;
    }
    Event ev;
    ev.name = claim(s.iri, s.line);
    ev.type = std::string(tl);
    ev.type_iri = type;
    ev.start = parse_time(s, s.start, "startTime");
    ev.end = parse_time(s, s.end, "endTime");
    if (ev.end < ev.start) {
      fail(s.end->line, fmt::format("event '{}' ends before it starts (start {}, end {}; expected "
                                    "end >= start)",
                                    ev.name, ev.start, ev.end));
    }
    ev.task_context = s.task_context;
    if (db::is_experiment_class(tl)) {
      if (experiment) {
        fail(s.line, fmt::format("a second experiment individual '{}' of knowrob:{} (the first "
                                 "is '{}'; expected one per file)",
                                 ev.name, tl, local_name(experiment->iri)));
      }
      experiment = &s;
      if (s.experiment && !s.experiment->empty()) ep.name = *s.experiment;
      ep.start = ev.start;
      ep.end = ev.end;
    }
    event_of.emplace(s.iri, ep.events.size());
    ep.events.push_back(std::move(ev));
  }
  // Links, once every individual is known.
  for (const Subject& s : c.subjects) {
    auto ev = event_of.find(s.iri);
    if (ev == event_of.end()) {
      if (!s.parts.empty() && !s.schema && !is_time(s)) {
        fail(s.parts.front().line,
             fmt::format("'{}' has knowrob:{} but is not an event (expected knowrob:startTime "
                         "and knowrob:endTime)",
                         local_name(s.iri), s.parts.front().role));
      }
      continue;
    }
    Event& e = ep.events[ev->second];
    for (const auto& p : s.parts) {
      if (event_of.count(p.iri)) {
        fail(p.line, fmt::format("event '{}' names the event '{}' as {} (expected an entity)",
                                 e.name, local_name(p.iri), p.role));
      }
      auto en = entity_of.find(p.iri);
      if (en == entity_of.end()) {
        Entity ne;
        ne.name = claim(p.iri, p.line);
        if (starts_with(p.iri, kAmevaLog)) {
          // Untyped, as an individual without rdf:type (above): its semantic map types it.
          ne.cls = "Thing";
          ne.class_iri = std::string(kOwl) + "Thing";
        } else {
          ne.cls = class_from_id(ne.name);
        }
        ne.kind = "other";
        en = entity_of.emplace(p.iri, ep.entities.size()).first;
        ep.entities.push_back(std::move(ne));
      }
      e.participants.push_back({p.role, ep.entities[en->second].name});
    }
    for (const auto& [child, line] : s.sub_actions) {
      auto ch = event_of.find(child);
      if (ch == event_of.end()) {
        fail(line, fmt::format("knowrob:subAction '{}' of '{}' is not an event in this log",
                               local_name(child), e.name));
      }
      ep.sub_actions.emplace_back(e.name, ep.events[ch->second].name);
    }
  }
  return doc;
}

Episode parse_event_owl(const std::string& path, std::string_view bytes, const std::string& id) {
  OwlDocument d = parse_owl(path, bytes, id);
  if (!d.episode) {
    throw Error(Error::Kind::InvalidInput,
                fmt::format("{}: an ontology, not an event log (it declares classes and has no "
                            "individual of an experiment class such as knowrob:UnrealExperiment)",
                            path));
  }
  return std::move(*d.episode);
}

}  // namespace placekb::ingest
