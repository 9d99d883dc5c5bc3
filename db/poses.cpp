#include "db/poses.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>

namespace placekb::db {

static_assert(std::endian::native == std::endian::little,
              "pose chunks are stored little-endian; add byte swapping for this platform");

PoseChunkWriter::PoseChunkWriter(const Store& store)
    : insert_(store.prepare(
          "INSERT INTO pose_chunks(entity_pk, t_first, t_last, n, data) VALUES (?,?,?,?,?)")) {}

void PoseChunkWriter::add(int64_t entity_pk, const PoseSample& s) {
  Buffer& b = buffers_[entity_pk];
  if (s.t < b.last_t) {
    throw Error(
        Error::Kind::InvalidInput,
        fmt::format("pose sample at t={} is earlier than the previous one at t={}", s.t, b.last_t));
  }
  if (s.t == b.last_t && !b.samples.empty()) {
    b.samples.back() = s;
    return;
  }
  if (b.samples.capacity() == 0) b.samples.reserve(kChunkSamples);
  b.samples.push_back(s);
  b.last_t = s.t;
  if (b.samples.size() == kChunkSamples) write_chunk(entity_pk, b.samples);
}

void PoseChunkWriter::flush() {
  for (auto& [pk, b] : buffers_) {
    if (!b.samples.empty()) write_chunk(pk, b.samples);
  }
}

void PoseChunkWriter::write_chunk(int64_t entity_pk, std::vector<PoseSample>& buf) {
  insert_.bind(1, entity_pk)
      .bind(2, buf.front().t)
      .bind(3, buf.back().t)
      .bind(4, static_cast<int64_t>(buf.size()))
      .bind_blob_static(5, buf.data(), buf.size() * sizeof(PoseSample));
  insert_.run();
  written_ += buf.size();
  buf.clear();
}

std::vector<PoseSample> decode_chunk(std::span<const std::byte> blob) {
  if (blob.size() % sizeof(PoseSample) != 0) {
    throw Error(Error::Kind::Database,
                fmt::format("corrupt pose chunk: {} bytes is not a multiple of 64", blob.size()));
  }
  std::vector<PoseSample> out(blob.size() / sizeof(PoseSample));
  if (!out.empty()) std::memcpy(out.data(), blob.data(), blob.size());
  return out;
}

PoseReader::PoseReader(const Store& store)
    : latest_(store.prepare("SELECT data FROM pose_chunks WHERE entity_pk = ? AND t_first <= ? "
                            "ORDER BY t_first DESC LIMIT 1")),
      range_(store.prepare(
          "SELECT data FROM pose_chunks WHERE entity_pk = ?1 AND t_last >= ?2 AND t_first <= ?3 "
          "ORDER BY t_first")) {}

std::optional<PoseSample> PoseReader::at(int64_t entity_pk, double t) {
  latest_.bind(1, entity_pk).bind(2, t);
  std::optional<PoseSample> result;
  if (latest_.step()) {
    auto blob = latest_.blob(0);
    size_t n = blob.size() / sizeof(PoseSample);
    // Binary search on t without decoding the whole chunk.
    size_t lo = 0, hi = n;  // first index with sample.t > t
    while (lo < hi) {
      size_t mid = (lo + hi) / 2;
      double tm;
      std::memcpy(&tm, blob.data() + mid * sizeof(PoseSample), sizeof(double));
      if (tm <= t)
        lo = mid + 1;
      else
        hi = mid;
    }
    if (lo > 0) {
      PoseSample s;
      std::memcpy(&s, blob.data() + (lo - 1) * sizeof(PoseSample), sizeof(PoseSample));
      result = s;
    }
  }
  latest_.reset();
  return result;
}

std::vector<PoseSample> PoseReader::range(int64_t entity_pk, double t0, double t1) {
  range_.bind(1, entity_pk).bind(2, t0).bind(3, t1);
  std::vector<PoseSample> out;
  while (range_.step()) {
    for (const auto& s : decode_chunk(range_.blob(0))) {
      if (s.t >= t0 && s.t <= t1) out.push_back(s);
    }
  }
  range_.reset();
  return out;
}

}  // namespace placekb::db
