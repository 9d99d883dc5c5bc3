// The schema, as a list of migrations applied in order through PRAGMA user_version.
//
// Invariants (docs/schema.md explains each table for users of plain sqlite3):
// - An episode owns its entities, events, links, pose chunks and extracted placements;
//   deleting the episode row removes them all (ON DELETE CASCADE). Ingest writes an
//   episode and everything it owns in one transaction, so a store never holds half an
//   episode.
// - Entity and event names are unique within an episode, not across episodes: the
//   integer pk is the identity, (episode_id, name) the user-facing one.
// - pose_chunks: for one entity the chunks do not overlap in time and each chunk's
//   samples are sorted by t, so "the latest sample at or before t" is one index probe
//   on (entity_pk, t_first) followed by a binary search inside one chunk.
// - Models are derived data: they can always be rebuilt from placements by `learn`.
//
// Never edit a migration that has shipped: append a new one.
#include "db/schema.h"

namespace placekb::db {

const std::array<std::string_view, 3> kMigrations = {
    // ---- version 1 ---------------------------------------------------------------
    R"sql(
CREATE TABLE episodes(
  id            INTEGER PRIMARY KEY,
  name          TEXT NOT NULL UNIQUE,
  kitchen       TEXT NOT NULL DEFAULT 'KITCHEN',
  human         TEXT NOT NULL DEFAULT 'UNKNOWN',
  context       TEXT NOT NULL DEFAULT 'UNKNOWN',
  table_name    TEXT NOT NULL DEFAULT 'UNKNOWN',
  start_time    REAL,
  end_time      REAL,
  source_files  TEXT NOT NULL,           -- JSON array of the files this episode came from
  content_hash  TEXT NOT NULL,           -- hash of the files' bytes; equal hash = no-op re-ingest
  ingested_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now'))
);

CREATE TABLE entities(
  pk          INTEGER PRIMARY KEY,
  episode_id  INTEGER NOT NULL REFERENCES episodes(id) ON DELETE CASCADE,
  name        TEXT NOT NULL,             -- the log's id, e.g. Cup_80jZ
  class       TEXT NOT NULL,             -- local class name, e.g. Cup
  class_iri   TEXT,                      -- full class IRI where the log gives one
  kind        TEXT NOT NULL DEFAULT 'object'
              CHECK (kind IN ('object','surface','hand','camera','other')),
  x REAL, y REAL, z REAL, qx REAL, qy REAL, qz REAL, qw REAL,   -- surface pose, if known
  sx REAL, sy REAL, sz REAL,                                   -- surface size, if known
  UNIQUE (episode_id, name)
);
CREATE INDEX entities_by_name  ON entities(name);
CREATE INDEX entities_by_class ON entities(class);

CREATE TABLE events(
  pk            INTEGER PRIMARY KEY,
  episode_id    INTEGER NOT NULL REFERENCES episodes(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,           -- e.g. GraspingSomething_itfB
  type          TEXT NOT NULL,           -- local type name, e.g. GraspingSomething
  type_iri      TEXT,                    -- full type IRI
  start_time    REAL,
  end_time      REAL,
  task_context  TEXT,
  UNIQUE (episode_id, name)
);
CREATE INDEX events_by_type ON events(type, start_time);
CREATE INDEX events_by_name ON events(name);
CREATE INDEX events_by_episode_time ON events(episode_id, start_time);

-- Who took part in an event, and how. ord keeps the order of the log (inContact pairs).
CREATE TABLE event_participants(
  event_pk   INTEGER NOT NULL REFERENCES events(pk) ON DELETE CASCADE,
  role       TEXT NOT NULL CHECK (role IN
               ('objectActedOn','performedBy','inContact','isSupported','isSupporting')),
  ord        INTEGER NOT NULL,
  entity_pk  INTEGER NOT NULL REFERENCES entities(pk) ON DELETE CASCADE,
  PRIMARY KEY (event_pk, role, ord)
) WITHOUT ROWID;
CREATE INDEX participants_by_entity ON event_participants(entity_pk, role);

CREATE TABLE sub_actions(
  parent_pk INTEGER NOT NULL REFERENCES events(pk) ON DELETE CASCADE,
  child_pk  INTEGER NOT NULL REFERENCES events(pk) ON DELETE CASCADE,
  PRIMARY KEY (parent_pk, child_pk)
) WITHOUT ROWID;
CREATE INDEX sub_actions_by_child ON sub_actions(child_pk);

-- Pose samples, in chunks: data is n records of 8 little-endian float64
-- (t, x, y, z, qx, qy, qz, qw), sorted by t. Read them as rows with
-- `placekb poses` (see docs/schema.md).
CREATE TABLE pose_chunks(
  pk         INTEGER PRIMARY KEY,
  entity_pk  INTEGER NOT NULL REFERENCES entities(pk) ON DELETE CASCADE,
  t_first    REAL NOT NULL,
  t_last     REAL NOT NULL,
  n          INTEGER NOT NULL CHECK (n > 0),
  data       BLOB NOT NULL CHECK (length(data) = n * 64)
);
CREATE UNIQUE INDEX pose_chunks_by_time ON pose_chunks(entity_pk, t_first);

-- One row per grasp (extracted from an episode) or per CSV row (imported).
-- A missing value is NULL (exported as NIL). x/y/yaw are in the map frame;
-- *_sx/_sy/_syaw in the frame of the surface, where its pose is known.
CREATE TABLE placements(
  pk             INTEGER PRIMARY KEY,
  episode_id     INTEGER REFERENCES episodes(id) ON DELETE CASCADE,  -- NULL for CSV rows
  source         TEXT NOT NULL,          -- 'episode' or the imported CSV's file name
  source_row     INTEGER,                -- CSV line number, for a stable export order
  kitchen        TEXT NOT NULL,
  human          TEXT NOT NULL,
  context        TEXT NOT NULL,
  table_name     TEXT NOT NULL,
  object         TEXT,                   -- entity name, when extracted
  type           TEXT NOT NULL,
  grasp_event    TEXT,
  arm            TEXT,                   -- LEFT / RIGHT / NULL
  from_location  TEXT, from_x REAL, from_y REAL, from_yaw REAL, from_time REAL,
  to_location    TEXT, to_x REAL,   to_y REAL,   to_yaw REAL,   to_time REAL,
  from_sx REAL, from_sy REAL, from_syaw REAL,
  to_sx REAL,   to_sy REAL,   to_syaw REAL,
  complete       INTEGER NOT NULL        -- 1 when both surfaces and poses are known
);
CREATE INDEX placements_by_key ON placements(kitchen, human, context, table_name, type);
CREATE INDEX placements_by_episode ON placements(episode_id);

-- Geometry of a kitchen's surfaces (e.g. the table), from surface entities of ingested
-- episodes or set by hand; used to clip costmap grids and for surface frames.
CREATE TABLE surfaces(
  kitchen  TEXT NOT NULL,
  name     TEXT NOT NULL,                -- as in placements.to_location, e.g. IslandArea
  x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL,
  qx REAL NOT NULL, qy REAL NOT NULL, qz REAL NOT NULL, qw REAL NOT NULL,
  sx REAL NOT NULL, sy REAL NOT NULL, sz REAL NOT NULL,
  PRIMARY KEY (kitchen, name)
);

CREATE TABLE type_aliases(
  alias    TEXT NOT NULL COLLATE NOCASE,  -- CRAM name, e.g. BOWL (matched case-insensitively)
  type     TEXT NOT NULL,                 -- VR type, e.g. BowlLarge
  builtin  INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY (alias, type)
);
INSERT INTO type_aliases(alias, type, builtin) VALUES
  ('BOWL','BowlLarge',1),
  ('SPOON','SpoonSoup',1), ('SPOON','SpoonDessert',1),
  ('KNIFE','KnifeTable',1),
  ('PLATE','PlateClassic28',1),
  ('CUP','Cup',1), ('CUP','GlassRound',1), ('CUP','GlassTall',1),
  ('BREAKFAST-CEREAL','JaNougatBits',1), ('BREAKFAST-CEREAL','KoellnMuesliKnusperHonigNuss',1),
  ('BREAKFAST-CEREAL','KoellnMuesliCranberry',1),
  ('MILK','BaerenMarkeFrischeAlpenmilch38',1),
  ('BOTTLE','HohesCOrange',1);

-- Learned models, one per (key, type, role). Derived from placements by `learn`.
CREATE TABLE models(
  pk              INTEGER PRIMARY KEY,
  kitchen TEXT NOT NULL, human TEXT NOT NULL, context TEXT NOT NULL, table_name TEXT NOT NULL,
  type            TEXT NOT NULL,
  role            TEXT NOT NULL CHECK (role IN ('storage','destination')),
  frame           TEXT NOT NULL DEFAULT 'map' CHECK (frame IN ('map','surface')),
  surface         TEXT,                  -- the surface whose frame is used (frame=surface)
  criterion       TEXT NOT NULL,
  n               INTEGER NOT NULL,      -- placements fitted
  k               INTEGER NOT NULL,      -- components
  score           REAL,                  -- silhouette score of the chosen k (NULL for k=1)
  bic             REAL,
  log_likelihood  REAL,                  -- mean per-sample log-likelihood
  fingerprint     TEXT NOT NULL,         -- hash of input rows and options
  symbolic_location TEXT,
  fitted_at       TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  UNIQUE (kitchen, human, context, table_name, type, role)
);

CREATE TABLE model_components(
  model_pk  INTEGER NOT NULL REFERENCES models(pk) ON DELETE CASCADE,
  idx       INTEGER NOT NULL,
  weight    REAL NOT NULL,
  mean_x REAL NOT NULL, mean_y REAL NOT NULL,
  cov_xx REAL NOT NULL, cov_xy REAL NOT NULL, cov_yy REAL NOT NULL,
  yaw_mu REAL NOT NULL, yaw_kappa REAL NOT NULL, yaw_var REAL NOT NULL,
  n         INTEGER NOT NULL,            -- placements assigned to this component
  PRIMARY KEY (model_pk, idx)
) WITHOUT ROWID;

-- A i <-> B j: destination component i of type_a relates to component j of type_b.
CREATE TABLE model_relations(
  kitchen TEXT NOT NULL, human TEXT NOT NULL, context TEXT NOT NULL, table_name TEXT NOT NULL,
  type_a TEXT NOT NULL, comp_a INTEGER NOT NULL,
  type_b TEXT NOT NULL, comp_b INTEGER NOT NULL,
  distance REAL NOT NULL,
  PRIMARY KEY (kitchen, human, context, table_name, type_a, comp_a, type_b)
) WITHOUT ROWID;

-- Readable views for plain sqlite3 users.
CREATE VIEW v_events AS
  SELECT ep.name AS episode, ev.name AS event, ev.type, ev.start_time, ev.end_time,
         (SELECT group_concat(en.name, ' ') FROM event_participants p JOIN entities en
            ON en.pk = p.entity_pk WHERE p.event_pk = ev.pk AND p.role = 'objectActedOn')
           AS object_acted_on,
         (SELECT group_concat(en.name, ' ') FROM event_participants p JOIN entities en
            ON en.pk = p.entity_pk WHERE p.event_pk = ev.pk AND p.role = 'performedBy')
           AS performed_by,
         (SELECT group_concat(en.name, ' ') FROM event_participants p JOIN entities en
            ON en.pk = p.entity_pk WHERE p.event_pk = ev.pk AND p.role = 'inContact')
           AS in_contact
  FROM events ev JOIN episodes ep ON ep.id = ev.episode_id;

CREATE VIEW v_entities AS
  SELECT ep.name AS episode, en.name AS entity, en.class, en.kind,
         (SELECT coalesce(sum(n),0) FROM pose_chunks c WHERE c.entity_pk = en.pk) AS pose_samples
  FROM entities en JOIN episodes ep ON ep.id = en.episode_id;

CREATE VIEW v_components AS
  SELECT m.kitchen, m.human, m.context, m.table_name, m.type, m.role, c.idx, c.weight,
         c.mean_x, c.mean_y, c.cov_xx, c.cov_xy, c.cov_yy, c.yaw_mu, c.yaw_kappa, c.n
  FROM models m JOIN model_components c ON c.model_pk = m.pk;
)sql",
    // ---- version 2: ontologies and triples (SPEC §9) -------------------------------
    R"sql(
-- An ingested OWL file without an experiment: its class hierarchy (db/ontology).
CREATE TABLE ontologies(
  id            INTEGER PRIMARY KEY,
  name          TEXT NOT NULL UNIQUE,    -- the file name, e.g. knowrob.owl
  path          TEXT NOT NULL,
  content_hash  TEXT NOT NULL,           -- equal hash = no-op re-ingest
  classes       INTEGER NOT NULL,        -- named classes it declares
  ingested_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now'))
);

-- The asserted rdfs:subClassOf edges between named classes, per ontology.
CREATE TABLE ontology_subclass(
  ontology_id INTEGER NOT NULL REFERENCES ontologies(id) ON DELETE CASCADE,
  sub   TEXT NOT NULL,                   -- full class IRIs
  super TEXT NOT NULL,
  PRIMARY KEY (ontology_id, sub, super)
) WITHOUT ROWID;

-- Derived: the transitive closure of every ontology's edges (sub strictly below super),
-- rebuilt by db/ontology whenever an ontology is added or removed. *_local are the
-- local names, for namespace-less (JSON, CSV) types and plain-atom queries.
CREATE TABLE class_closure(
  super       TEXT NOT NULL,
  sub         TEXT NOT NULL,
  super_local TEXT NOT NULL,
  sub_local   TEXT NOT NULL,
  PRIMARY KEY (super, sub)
) WITHOUT ROWID;
CREATE INDEX class_closure_by_super_local ON class_closure(super_local, sub);
CREATE INDEX class_closure_by_sub ON class_closure(sub, super);

-- The xmlns prefixes the ingested OWL files declare (prefix -> namespace IRI).
CREATE TABLE namespaces(
  prefix      TEXT NOT NULL,
  iri         TEXT NOT NULL,
  episode_id  INTEGER REFERENCES episodes(id) ON DELETE CASCADE,
  ontology_id INTEGER REFERENCES ontologies(id) ON DELETE CASCADE
);
CREATE INDEX namespaces_by_prefix ON namespaces(prefix);

-- Every triple of the ingested OWL files (episode logs and ontologies), for
-- placekb_rdf/3: s and p are IRIs or _:blank nodes; o is an IRI or blank node when
-- o_type is NULL, else a literal's text with its datatype IRI ('' when it has none)
-- and language ('' when it has none).
CREATE TABLE rdf_triples(
  episode_id  INTEGER REFERENCES episodes(id) ON DELETE CASCADE,
  ontology_id INTEGER REFERENCES ontologies(id) ON DELETE CASCADE,
  s      TEXT NOT NULL,
  p      TEXT NOT NULL,
  o      TEXT NOT NULL,
  o_type TEXT,
  o_lang TEXT
);
CREATE INDEX rdf_triples_by_s ON rdf_triples(s, p);
CREATE INDEX rdf_triples_by_o ON rdf_triples(o, p);
CREATE INDEX rdf_triples_by_p ON rdf_triples(p);
CREATE INDEX rdf_triples_by_episode ON rdf_triples(episode_id);
CREATE INDEX rdf_triples_by_ontology ON rdf_triples(ontology_id);
CREATE INDEX events_by_type_iri ON events(type_iri);
CREATE INDEX entities_by_class_iri ON entities(class_iri);
)sql",
    // ---- version 3: the arrangement model (SPEC §8) -----------------------------
    R"sql(
-- Each type's outline on the table: circle(length = diameter) or box(length along the
-- object's yaw, width across), metres. '*' is the fallback for types without a row.
CREATE TABLE footprints(
  type     TEXT PRIMARY KEY,
  shape    TEXT NOT NULL CHECK (shape IN ('circle','box')),
  length   REAL NOT NULL CHECK (length > 0),
  width    REAL NOT NULL CHECK (width > 0),
  builtin  INTEGER NOT NULL DEFAULT 0
);
INSERT INTO footprints(type, shape, length, width, builtin) VALUES
  ('BowlLarge','circle',0.16,0.16,1), ('PlateClassic28','circle',0.28,0.28,1),
  ('SpoonSoup','box',0.18,0.04,1), ('SpoonDessert','box',0.14,0.03,1),
  ('KnifeTable','box',0.22,0.025,1), ('ForkTable','box',0.19,0.03,1),
  ('Cup','circle',0.09,0.09,1), ('GlassRound','circle',0.08,0.08,1),
  ('GlassTall','circle',0.07,0.07,1),
  ('JaNougatBits','box',0.19,0.07,1), ('KoellnMuesliKnusperHonigNuss','box',0.19,0.07,1),
  ('KoellnMuesliCranberry','box',0.19,0.07,1),
  ('BaerenMarkeFrischeAlpenmilch38','box',0.07,0.07,1), ('HohesCOrange','circle',0.08,0.08,1),
  ('*','circle',0.10,0.10,1);

-- Placement classes (dish, cutlery, drink, shared, ...): seats are learned from dish and
-- cutlery; shared objects belong to the table; a sparse type borrows its class's shape.
CREATE TABLE placement_classes(
  type     TEXT PRIMARY KEY,
  class    TEXT NOT NULL,
  builtin  INTEGER NOT NULL DEFAULT 0
);
INSERT INTO placement_classes(type, class, builtin) VALUES
  ('BowlLarge','dish',1), ('PlateClassic28','dish',1),
  ('SpoonSoup','cutlery',1), ('SpoonDessert','cutlery',1), ('KnifeTable','cutlery',1),
  ('ForkTable','cutlery',1),
  ('Cup','drink',1), ('GlassRound','drink',1), ('GlassTall','drink',1),
  ('BaerenMarkeFrischeAlpenmilch38','shared',1), ('JaNougatBits','shared',1),
  ('KoellnMuesliKnusperHonigNuss','shared',1), ('KoellnMuesliCranberry','shared',1),
  ('HohesCOrange','shared',1);

-- Learned seats per key: a pose (x, y, facing: from the person into the table) and the
-- seat's weight (its share of the dish and cutlery placements, smoothed).
CREATE TABLE seats(
  kitchen TEXT NOT NULL, human TEXT NOT NULL, context TEXT NOT NULL, table_name TEXT NOT NULL,
  idx     INTEGER NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL, facing REAL NOT NULL,
  weight  REAL NOT NULL,
  n       INTEGER NOT NULL,
  PRIMARY KEY (kitchen, human, context, table_name, idx)
) WITHOUT ROWID;

-- Relative placement models. anchor '' is a type's own model: components in the seat frame
-- (r = along the seat's right, f = forward; yaw relative to facing), or in the map frame when
-- scope is 'table' (shared objects). anchor A is the offset model of the type relative to
-- a placed A at the same seat (seat frame). seat_weights: per seat, the type's weight.
CREATE TABLE arrangement_models(
  kitchen TEXT NOT NULL, human TEXT NOT NULL, context TEXT NOT NULL, table_name TEXT NOT NULL,
  type    TEXT NOT NULL,
  anchor  TEXT NOT NULL DEFAULT '',
  seat    INTEGER NOT NULL DEFAULT -1,   -- offsets: the seat's own (shrunk), -1 pooled
  anchor_class TEXT NOT NULL DEFAULT '',
  scope   TEXT NOT NULL CHECK (scope IN ('seat','table')),
  choice  TEXT NOT NULL,                 -- how the shape was chosen: own k/floor, borrowed, ...
  n       INTEGER NOT NULL,
  spread  REAL NOT NULL DEFAULT 0,       -- sum_k pi_k sqrt(det S_k)
  seat_weights TEXT NOT NULL DEFAULT '', -- space-separated weights, one per seat
  PRIMARY KEY (kitchen, human, context, table_name, type, anchor, seat)
) WITHOUT ROWID;

CREATE TABLE arrangement_components(
  kitchen TEXT NOT NULL, human TEXT NOT NULL, context TEXT NOT NULL, table_name TEXT NOT NULL,
  type    TEXT NOT NULL,
  anchor  TEXT NOT NULL DEFAULT '',
  seat    INTEGER NOT NULL DEFAULT -1,
  idx     INTEGER NOT NULL,
  weight  REAL NOT NULL,
  mean_r REAL NOT NULL, mean_f REAL NOT NULL,
  cov_rr REAL NOT NULL, cov_rf REAL NOT NULL, cov_ff REAL NOT NULL,
  yaw_mu REAL NOT NULL, yaw_kappa REAL NOT NULL,
  PRIMARY KEY (kitchen, human, context, table_name, type, anchor, seat, idx)
) WITHOUT ROWID;
)sql",
};

}  // namespace placekb::db
