// Content hashes of episode files, so that re-ingesting identical files is a no-op.
//
// The hash is XXH64 (seed 0), computed incrementally so a pose stream is hashed while it
// is parsed rather than in a second pass. It identifies content, it is not a security
// measure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace placekb::ingest {

class Hasher {
 public:
  Hasher() { reset(); }
  void reset(uint64_t seed = 0);
  void update(const void* data, size_t n);
  void update(std::string_view s) { update(s.data(), s.size()); }
  uint64_t digest() const;

 private:
  uint64_t v_[4];
  uint64_t total_ = 0;
  unsigned char buf_[32];
  size_t buffered_ = 0;
  uint64_t seed_ = 0;
};

uint64_t hash_bytes(const void* data, size_t n);
// XXH64 of a whole file, read in blocks. Throws Error(InvalidInput) when unreadable.
uint64_t hash_file(const std::string& path);
std::string hex64(uint64_t h);

}  // namespace placekb::ingest
