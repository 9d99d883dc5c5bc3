// The one writer: turns parsed episodes and pose batches into rows.
//
// Owns prepared statements on one Store and is used by one thread only (the thread that
// owns the Store). Per episode: begin() decides (new / unchanged / conflict / replace) and
// writes the episode, its entities, events and links; add() writes pose batches; finish()
// flushes the chunks and stores the content hash. With per_episode_txn each episode is its
// own transaction (BEGIN IMMEDIATE ... COMMIT, rolled back by abort() or on destruction);
// otherwise the caller holds one transaction around all episodes.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/poses.h"
#include "db/store.h"
#include "ingest/episode.h"
#include "ingest/ingest.h"
#include "ingest/rawdata.h"

namespace placekb::ingest {

// Everything that identifies an episode's content: the effective key and the files.
struct EpisodeSource {
  std::string kitchen, human, context, table;  // the log's own, else the options'
  std::string event_path, raw_path;            // raw_path empty when there is none
  uint64_t event_hash = 0;
};

// "xxh64:<hex>" over the key, the event log's hash and the pose stream's hash (if any).
// File paths do not enter it: moving the files does not change the content.
std::string content_hash(const EpisodeSource& src, std::optional<uint64_t> raw_hash);

class Writer {
 public:
  Writer(const db::Store& store, const Options& opts, bool per_episode_txn);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Starts writing ep. Returns Unchanged when the store already holds this content (nothing
  // is written, do not call add/finish), else Added or Replaced. raw_hash computes the pose
  // stream's hash; it is called only when an episode of that name exists.
  // Throws Error(Conflict) for different content under an existing name without replace.
  EpisodeResult::Status begin(const Episode& ep, const EpisodeSource& src,
                              const std::function<uint64_t()>& raw_hash);
  void add(PoseBatch& batch);
  // Completes the episode begun last. raw_hash: the stream's hash, if it has one.
  EpisodeResult finish(std::optional<uint64_t> raw_hash);
  void abort();  // drops the episode begun last (per-episode transactions only)
  const db::Store& store() const { return store_; }

 private:
  int64_t insert_entity(const Entity& en);  // the entities row of en in the current episode
  const db::Store& store_;
  Options opts_;
  bool per_episode_txn_;
  db::Statement find_, delete_, insert_episode_, insert_entity_, insert_event_, insert_part_,
      insert_sub_, set_hash_;
  std::optional<db::Transaction> txn_;
  std::optional<db::PoseChunkWriter> poses_;
  EpisodeSource src_;
  EpisodeResult current_;
  std::vector<int64_t> entity_pks_;  // by local index
};

}  // namespace placekb::ingest
