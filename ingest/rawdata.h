// The pose stream, RawData_<id>.json (SPEC §1.3): a sequence of JSON documents,
// concatenated or one per line, each a frame
//   legacy: {"timestamp": t, "actors":   [{"name": id, "pos": {x,y,z}, "rot": {w,x,y,z}, "bones":
//   [...]}]} newer:  {"timestamp": t, "entities": [{"id": id, "class": c, "loc": {x,y,z}, "rot":
//   {x,y,z,w}}]}
// Bones are skipped.
//
// Memory stays bounded whatever the file size: the file is read in fixed windows, each
// window goes through simdjson's document-stream API (iterate_many), and the incomplete
// document at a window's end (truncated_bytes) is carried into the next window. Only the
// current window, one simdjson parser and the current batch of samples are in memory.
//
// Samples leave the reader in batches that name actors by a local index: declared
// entities first (in Episode::entities order), then actors first seen in the stream, which
// the batch carries as new entities of kind "other" (class = id prefix before the last '_').
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "db/poses.h"
#include "ingest/episode.h"

namespace placekb::ingest {

struct RawDataOptions {
  size_t window = 8u << 20;      // bytes read per window; also the largest frame accepted
  size_t batch = 1u << 20;       // simdjson batch size (a frame must fit in one batch)
  size_t batch_samples = 16384;  // samples per PoseBatch handed to the sink
};

struct PoseBatch {
  std::vector<Entity> new_entities;  // local indices first_new, first_new + 1, ...
  uint32_t first_new = 0;
  struct Item {
    uint32_t entity;  // local index
    db::PoseSample s;
  };
  std::vector<Item> samples;
  void clear() {
    new_entities.clear();
    samples.clear();
  }
};

class RawDataReader {
 public:
  RawDataReader(std::string path, const std::vector<Entity>& declared, RawDataOptions opts = {});

  // Streams the whole file. sink gets each full batch and the last partial one; it may move
  // the batch's contents away, and returns false to stop early (then run returns false).
  // Throws Error(InvalidInput) "path: byte N: expected ..." for a malformed frame.
  bool run(const std::function<bool(PoseBatch&)>& sink);

  uint64_t content_hash() const { return hash_; }  // XXH64 of the file's bytes (after run)
  uint64_t samples() const { return samples_; }
  uint64_t bytes_read() const { return bytes_; }

 private:
  struct SvHash {
    using is_transparent = void;
    size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
  };
  uint32_t resolve(std::string_view name, PoseBatch& batch);

  std::string path_;
  RawDataOptions opts_;
  std::unordered_map<std::string, uint32_t, SvHash, std::equal_to<>> index_;
  std::vector<double> last_t_;  // per local index
  uint32_t next_index_ = 0;
  uint64_t hash_ = 0, samples_ = 0, bytes_ = 0;
};

}  // namespace placekb::ingest
