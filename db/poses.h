// Pose samples and their chunked on-disk layout (see the pose_chunks table).
//
// A chunk is up to kChunkSamples records of 8 little-endian float64
// (t, x, y, z, qx, qy, qz, qw) for one entity, sorted by t. Chunks let ingest write
// well above SQLite's single-row insert rate while "latest sample at or before t"
// stays one B-tree probe plus a binary search.
#pragma once

#include <cstdint>
#include <optional>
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

// Reads samples back. Keeps its prepared statements, so reuse one reader for many calls.
class PoseReader {
 public:
  explicit PoseReader(const Store& store);
  // The latest sample of the entity at or before t, or nullopt when there is none.
  std::optional<PoseSample> at(int64_t entity_pk, double t);
  // All samples with t in [t0, t1], in time order.
  std::vector<PoseSample> range(int64_t entity_pk, double t0, double t1);

 private:
  Statement latest_;
  Statement range_;
};

// Decodes one chunk's blob (copy: SQLite's blob pointer has no alignment guarantee).
std::vector<PoseSample> decode_chunk(std::span<const std::byte> blob);

}  // namespace placekb::db
