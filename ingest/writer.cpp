#include "ingest/writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "base/error.h"
#include "db/ontology.h"
#include "db/surfaces.h"
#include "ingest/hash.h"

namespace placekb::ingest {
namespace {

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      out += fmt::format("\\u{:04x}", u);
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// NULL for an empty IRI.
std::optional<std::string_view> or_null(const std::string& s) {
  return s.empty() ? std::nullopt : std::optional<std::string_view>(s);
}

}  // namespace

std::string content_hash(const EpisodeSource& src, std::optional<uint64_t> raw_hash) {
  std::string text = fmt::format(
      "placekb-episode/1\nkitchen={}\nhuman={}\ncontext={}\ntable={}\nevents={}\nraw={}\n",
      src.kitchen, src.human, src.context, src.table, hex64(src.event_hash),
      raw_hash ? hex64(*raw_hash) : "none");
  return "xxh64:" + hex64(hash_bytes(text.data(), text.size()));
}

Writer::Writer(const db::Store& store, const Options& opts, bool per_episode_txn)
    : store_(store), opts_(opts), per_episode_txn_(per_episode_txn) {
  find_ = store.prepare("SELECT id, content_hash FROM episodes WHERE name = ?");
  delete_ = store.prepare("DELETE FROM episodes WHERE id = ?");
  insert_episode_ = store.prepare(
      "INSERT INTO episodes(name, kitchen, human, context, table_name, start_time, end_time, "
      "source_files, content_hash) VALUES (?,?,?,?,?,?,?,?,?)");
  insert_entity_ = store.prepare(
      "INSERT INTO entities(episode_id, name, class, class_iri, kind, x, y, z, qx, qy, qz, qw, "
      "sx, sy, sz) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  insert_event_ = store.prepare(
      "INSERT INTO events(episode_id, name, type, type_iri, start_time, end_time, task_context) "
      "VALUES (?,?,?,?,?,?,?)");
  insert_part_ = store.prepare(
      "INSERT INTO event_participants(event_pk, role, ord, entity_pk) VALUES (?,?,?,?)");
  insert_sub_ =
      store.prepare("INSERT OR IGNORE INTO sub_actions(parent_pk, child_pk) VALUES (?,?)");
  set_hash_ = store.prepare("UPDATE episodes SET content_hash = ? WHERE id = ?");
}

Writer::~Writer() = default;

EpisodeResult::Status Writer::begin(const Episode& ep, const EpisodeSource& src,
                                    const std::function<uint64_t()>& raw_hash) {
  src_ = src;
  current_ = EpisodeResult{};
  current_.name = ep.name;
  entity_pks_.clear();
  poses_.reset();

  std::optional<int64_t> existing;
  std::string full_hash;
  find_.bind(1, ep.name);
  std::string stored_hash;
  if (find_.step()) {
    existing = find_.int64(0);
    stored_hash = find_.text(1);
  }
  find_.reset();
  if (existing) {
    full_hash = content_hash(
        src, src.raw_path.empty() ? std::nullopt : std::optional<uint64_t>(raw_hash()));
    if (full_hash == stored_hash) {
      current_.status = EpisodeResult::Status::Unchanged;
      current_.episode_id = *existing;
      return current_.status;
    }
    if (!opts_.replace) {
      throw Error(Error::Kind::Conflict,
                  fmt::format("{}: episode '{}' is already in the store with different content "
                              "(expected identical files; use --replace to overwrite it)",
                              src.event_path, ep.name));
    }
  }
  current_.status = existing ? EpisodeResult::Status::Replaced : EpisodeResult::Status::Added;
  if (per_episode_txn_) txn_.emplace(store_);
  if (existing) delete_.bind(1, *existing).run();

  // fmt, not "[" + std::string: g++ 12 at -O3 (the pack's Release build) reports a false
  // -Wrestrict inside std::string's operator+ here (GCC bug 105329).
  const std::string sources =
      src.raw_path.empty()
          ? fmt::format("[{}]", json_string(src.event_path))
          : fmt::format("[{},{}]", json_string(src.event_path), json_string(src.raw_path));
  // Until finish() stores the real hash, the row carries one that matches no content.
  insert_episode_
      .bind_all(ep.name, src.kitchen, src.human, src.context, src.table, ep.start, ep.end, sources,
                std::string("pending"))
      .run();
  current_.episode_id = store_.last_insert_rowid();

  std::unordered_map<std::string, int64_t> entity_pk;
  for (const Entity& en : ep.entities) {
    const int64_t pk = insert_entity(en);
    entity_pks_.push_back(pk);
    entity_pk.emplace(en.name, pk);
    if (en.pose && en.size) {
      const auto& p = *en.pose;
      const auto& z = *en.size;
      db::put_surface(store_, {src.kitchen, en.name, p[0], p[1], p[2], p[3], p[4], p[5], p[6], z[0],
                               z[1], z[2]});
    }
  }
  std::unordered_map<std::string, int64_t> event_pk;
  for (const Event& ev : ep.events) {
    auto& s = insert_event_;
    s.bind(1, current_.episode_id).bind(2, ev.name).bind(3, ev.type).bind(4, or_null(ev.type_iri));
    s.bind(5, ev.start).bind(6, ev.end).bind(7, ev.task_context);
    s.run();
    int64_t pk = store_.last_insert_rowid();
    event_pk.emplace(ev.name, pk);
    std::map<std::string, int> ord;
    for (const Participant& p : ev.participants) {
      auto it = entity_pk.find(p.entity);
      if (it == entity_pk.end()) {
        throw Error(Error::Kind::Internal,
                    fmt::format("event {} names undeclared entity {}", ev.name, p.entity));
      }
      insert_part_.bind_all(pk, p.role, ord[p.role]++, it->second).run();
    }
  }
  for (const auto& [parent, child] : ep.sub_actions) {
    insert_sub_.bind_all(event_pk.at(parent), event_pk.at(child)).run();
  }
  if (!ep.triples.empty() || !ep.prefixes.empty()) {
    db::store_episode_rdf(store_, current_.episode_id, ep.prefixes, ep.triples);
  }
  current_.entities = ep.entities.size();
  current_.events = ep.events.size();
  poses_.emplace(store_);
  return current_.status;
}

int64_t Writer::insert_entity(const Entity& en) {
  auto& s = insert_entity_;
  s.bind(1, current_.episode_id).bind(2, en.name).bind(3, en.cls).bind(4, or_null(en.class_iri));
  s.bind(5, en.kind);
  for (size_t i = 0; i < 7; ++i)
    s.bind(6 + static_cast<int>(i), en.pose ? std::optional((*en.pose)[i]) : std::nullopt);
  for (size_t i = 0; i < 3; ++i)
    s.bind(13 + static_cast<int>(i), en.size ? std::optional((*en.size)[i]) : std::nullopt);
  s.run();
  return store_.last_insert_rowid();
}

void Writer::add(PoseBatch& batch) {
  if (!batch.new_entities.empty()) {
    if (batch.first_new != entity_pks_.size()) {
      throw Error(Error::Kind::Internal, "pose batch entities out of order");
    }
    for (const Entity& en : batch.new_entities) entity_pks_.push_back(insert_entity(en));
    current_.entities += batch.new_entities.size();
  }
  for (const auto& item : batch.samples) poses_->add(entity_pks_[item.entity], item.s);
  current_.samples += batch.samples.size();
}

EpisodeResult Writer::finish(std::optional<uint64_t> raw_hash) {
  poses_->flush();
  current_.samples = poses_->samples_written();  // a repeated t replaces, so count chunks
  poses_.reset();
  set_hash_.bind(1, content_hash(src_, raw_hash)).bind(2, current_.episode_id).run();
  if (opts_.before_commit) opts_.before_commit(store_, current_.episode_id);
  if (txn_) {
    txn_->commit();
    txn_.reset();
  }
  return current_;
}

void Writer::abort() {
  poses_.reset();
  txn_.reset();  // rolls back
}

}  // namespace placekb::ingest
