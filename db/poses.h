// Pose samples and their chunked on-disk layout (see the pose_chunks table).
//
// A chunk is up to kChunkSamples records of 8 little-endian float64
// (t, x, y, z, qx, qy, qz, qw) for one entity, sorted by t. Chunks let ingest write
// well above SQLite's single-row insert rate while "latest sample at or before t"
// stays a binary search over the entity's chunks (t_first) plus one inside a chunk.
// This module is the only code that knows the layout: the chunk writer, the reader and
// the samples as rows (`placekb poses`).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "db/store.h"

namespace placekb::db {

struct PoseSample {
  double t, x, y, z, qx, qy, qz, qw;
};
static_assert(sizeof(PoseSample) == 64);

inline constexpr size_t kChunkSamples = 128;

// Buffers samples per entity and writes full chunks through one prepared statement.
// Samples of one entity must arrive in non-decreasing t (a RawData stream is in time
// order): add() throws Error(InvalidInput) for an earlier t, so chunks never overlap.
// A second sample at the same t replaces the first (the later log line wins).
// REQUIRES: the caller holds a write transaction on store from first add() to flush().
class PoseChunkWriter {
 public:
  explicit PoseChunkWriter(const Store& store);
  void add(int64_t entity_pk, const PoseSample& s);
  void flush();  // writes every partial chunk
  uint64_t samples_written() const { return written_; }

 private:
  void write_chunk(int64_t entity_pk, std::vector<PoseSample>& buf);
  Statement insert_;
  struct Buffer {
    std::vector<PoseSample> samples;
    double last_t = -1e300;  // t of the last sample added, also after a flush
  };
  std::unordered_map<int64_t, Buffer> buffers_;
  uint64_t written_ = 0;
};

// Reads samples back: the one implementation of "the latest sample at or before t".
//
// The reader caches each entity's chunk directory (t_first and pk of every chunk) and
// reads a chunk through an incremental blob handle, so a lookup is one binary search in
// memory plus about eight small reads, instead of an index probe and a copy of the
// whole 8 KB chunk. The caches are valid for one ChangeStamp: while the blob handle is
// open the connection's read transaction cannot end, so only this connection's writes
// can change what the reader sees (one counter read); once it is closed the next lookup
// checks the stamp in the read transaction it reads from (see ReadSnapshot).
// The open blob handle keeps the read transaction open, like a half-stepped statement:
// call release() before writing or to let go of the snapshot.
// Not thread-safe (like Store); REQUIRES: the store outlives the reader.
class PoseReader {
 public:
  explicit PoseReader(const Store& store);
  ~PoseReader();
  PoseReader(const PoseReader&) = delete;
  PoseReader& operator=(const PoseReader&) = delete;
  // The latest sample of the entity at or before t, or nullopt when there is none.
  std::optional<PoseSample> at(int64_t entity_pk, double t);
  // All samples with t in [t0, t1], in time order.
  std::vector<PoseSample> range(int64_t entity_pk, double t0, double t1);
  // The stamp the caches are valid for, after dropping them if the store has changed:
  // callers that cache what they read beside the reader (names resolved to pks) compare it.
  const ChangeStamp& stamp();
  // Closes the blob handle (and so lets go of its read transaction).
  void release() noexcept;

 private:
  struct ChunkDir {
    std::vector<double> t_first;
    std::vector<int64_t> pk;
  };
  bool current() const;
  void adopt(const ChangeStamp& now);
  const ChunkDir& directory(int64_t entity_pk);
  std::optional<PoseSample> read_latest(int64_t entity_pk, double t);
  const Store* store_;
  Statement dir_;
  Statement range_;
  std::unordered_map<int64_t, ChunkDir> dirs_;
  ChangeStamp stamp_;
  sqlite3_blob* blob_ = nullptr;
};

// One pose sample as a row, with the names of its episode and entity.
struct PoseRow {
  std::string_view episode, entity;
  PoseSample s;
};

// Every sample of the selected entities (all when both filters are nullopt), in the
// order (episode id, entity pk, t): how `placekb poses` prints the chunks as rows. f is
// called once per sample; the names are valid during the call.
void for_each_pose_row(const Store& store, const std::optional<std::string>& episode,
                       const std::optional<std::string>& entity,
                       const std::function<void(const PoseRow&)>& f);

// The pose samples of one episode's entities (what `placekb remove --episode` reports).
int64_t count_episode_samples(const Store& store, int64_t episode_id);

// Decodes one chunk's blob (copy: SQLite's blob pointer has no alignment guarantee).
std::vector<PoseSample> decode_chunk(std::span<const std::byte> blob);

}  // namespace placekb::db
