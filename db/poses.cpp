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
    : store_(&store),
      dir_(store.prepare(
          "SELECT t_first, pk FROM pose_chunks WHERE entity_pk = ? ORDER BY t_first")),
      range_(store.prepare(
          "SELECT data FROM pose_chunks WHERE entity_pk = ?1 AND t_last >= ?2 AND t_first <= ?3 "
          "ORDER BY t_first")) {}

PoseReader::~PoseReader() {
  release();
}

void PoseReader::release() noexcept {
  if (blob_) sqlite3_blob_close(blob_);
  blob_ = nullptr;
}

bool PoseReader::current() const {
  // While blob_ is open its read transaction has not ended since stamp_ was taken in it,
  // so only this connection's own writes can have changed anything.
  return blob_ && store_->total_changes() == stamp_.changes;
}

void PoseReader::adopt(const ChangeStamp& now) {
  release();  // a replaced chunk may reuse the pk
  if (now != stamp_) {
    dirs_.clear();
    stamp_ = now;
  }
}

const ChangeStamp& PoseReader::stamp() {
  if (!current()) adopt(store_->change_stamp());
  return stamp_;
}

const PoseReader::ChunkDir& PoseReader::directory(int64_t entity_pk) {
  auto it = dirs_.find(entity_pk);
  if (it != dirs_.end()) return it->second;
  if (dirs_.size() >= 64) dirs_.clear();  // bound the cache; directories are cheap to reload
  ChunkDir d;
  dir_.bind(1, entity_pk);
  while (dir_.step()) {
    d.t_first.push_back(dir_.real(0));
    d.pk.push_back(dir_.int64(1));
  }
  dir_.reset();
  return dirs_.emplace(entity_pk, std::move(d)).first->second;
}

std::optional<PoseSample> PoseReader::at(int64_t entity_pk, double t) {
  if (current()) return read_latest(entity_pk, t);
  // Check the stamp in the snapshot that the reads below come from; the blob handle they
  // open keeps it.
  const ReadSnapshot snap(*store_);
  adopt(snap.stamp());
  return read_latest(entity_pk, t);
}

std::optional<PoseSample> PoseReader::read_latest(int64_t entity_pk, double t) {
  const ChunkDir& d = directory(entity_pk);
  auto ub = std::upper_bound(d.t_first.begin(), d.t_first.end(), t);
  if (ub == d.t_first.begin()) return std::nullopt;
  const int64_t chunk = d.pk[static_cast<size_t>(ub - d.t_first.begin() - 1)];
  sqlite3* db = store_->handle();
  int rc = blob_ ? sqlite3_blob_reopen(blob_, chunk) : SQLITE_ERROR;
  if (rc != SQLITE_OK) {
    release();
    rc = sqlite3_blob_open(db, "main", "pose_chunks", "data", chunk, 0, &blob_);
    if (rc != SQLITE_OK) {
      release();
      check_sqlite(db, rc, "open pose chunk");
    }
  }
  const int bytes = sqlite3_blob_bytes(blob_);
  constexpr int kRec = static_cast<int>(sizeof(PoseSample));
  if (bytes <= 0 || bytes % kRec != 0) {
    throw Error(
        Error::Kind::Database,
        fmt::format("corrupt pose chunk {}: {} bytes is not a multiple of 64", chunk, bytes));
  }
  auto read = [&](void* out, int n, int offset) {
    int r = sqlite3_blob_read(blob_, out, n, offset);
    if (r != SQLITE_OK) {
      release();
      check_sqlite(db, r, "read pose chunk");
    }
  };
  // First sample with sample.t > t; the chunk's first sample has t_first <= t.
  int lo = 1, hi = bytes / kRec;
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    double tm;
    read(&tm, sizeof tm, mid * kRec);
    if (tm <= t) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  PoseSample s;
  read(&s, kRec, (lo - 1) * kRec);
  return s;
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

void for_each_pose_row(const Store& store, const std::optional<std::string>& episode,
                       const std::optional<std::string>& entity,
                       const std::function<void(const PoseRow&)>& f) {
  auto q = store.prepare(
      "SELECT ep.name, en.name, c.data FROM pose_chunks c "
      "JOIN entities en ON en.pk = c.entity_pk JOIN episodes ep ON ep.id = en.episode_id "
      "WHERE (?1 IS NULL OR ep.name = ?1) AND (?2 IS NULL OR en.name = ?2) "
      "ORDER BY ep.id, en.pk, c.t_first");
  q.bind(1, episode).bind(2, entity);
  while (q.step()) {
    PoseRow row{q.text_view(0), q.text_view(1), {}};
    for (const auto& s : decode_chunk(q.blob(2))) {
      row.s = s;
      f(row);
    }
  }
}

int64_t count_episode_samples(const Store& store, int64_t episode_id) {
  auto q = store.prepare(
      "SELECT coalesce(sum(c.n), 0) FROM pose_chunks c JOIN entities en ON en.pk = c.entity_pk "
      "WHERE en.episode_id = ?1");
  q.bind(1, episode_id);
  q.step();
  return q.int64(0);
}

}  // namespace placekb::db
