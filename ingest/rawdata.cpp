#include "ingest/rawdata.h"

#include <fmt/format.h>
#include <simdjson.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "base/error.h"
#include "ingest/hash.h"

namespace placekb::ingest {
namespace od = simdjson::ondemand;
namespace {

bool is_ws(char c) {
  return c == ' ' || c == '\n' || c == '\r' || c == '\t';
}

// Where a frame went wrong: file offset of the iterator's position (or of the frame).
struct Frame {
  const std::string& path;
  const char* win;  // window start
  uint64_t base;    // file offset of win[0]
  size_t doc_off;   // offset of the frame within the window
  od::document_reference& doc;

  uint64_t where() {
    const char* p = nullptr;
    if (!doc.current_location().get(p) && p >= win) return base + static_cast<uint64_t>(p - win);
    return base + doc_off;
  }
  [[noreturn]] void fail(std::string_view what, simdjson::error_code e = simdjson::SUCCESS) {
    std::string why;
    if (e == simdjson::INCORRECT_TYPE) {
      why = "";
    } else if (e == simdjson::NUMBER_ERROR) {
      why = " (found a number out of range)";
    } else if (e != simdjson::SUCCESS) {
      why = fmt::format(" ({})", simdjson::error_message(e));
    }
    throw Error(Error::Kind::InvalidInput,
                fmt::format("{}: byte {}: expected {}{}", path, where(), what, why));
  }
};

inline double number(Frame& fr, od::value v, const char* what) {
  double d;
  if (auto e = v.get_double().get(d)) fr.fail(what, e);
  if (!std::isfinite(d)) fr.fail(what);
  return d;
}

// Reads {"x":..,"y":..,"z":..[,"w":..]} into out[0..2] (+ out[3] = w when want_w).
inline void vec(Frame& fr, od::value v, bool want_w, double* out, const char* what) {
  od::object o;
  if (auto e = v.get_object().get(o)) fr.fail(what, e);
  unsigned seen = 0;
  for (auto fres : o) {
    od::field f;
    if (auto e = std::move(fres).get(f)) fr.fail(what, e);
    od::raw_json_string k = f.key();
    int i = k == "x" ? 0 : k == "y" ? 1 : k == "z" ? 2 : (want_w && k == "w") ? 3 : -1;
    if (i < 0) continue;
    out[i] = number(fr, f.value(), what);
    seen |= 1u << i;
  }
  if (seen != (want_w ? 15u : 7u)) fr.fail(what);
}

}  // namespace

RawDataReader::RawDataReader(std::string path, const std::vector<Entity>& declared,
                             RawDataOptions opts)
    : path_(std::move(path)), opts_(opts) {
  for (const auto& e : declared) index_.emplace(e.name, next_index_++);
  last_t_.assign(next_index_, -INFINITY);
  if (opts_.window < 64) opts_.window = 64;
  if (opts_.batch > opts_.window) opts_.batch = opts_.window;
  if (opts_.batch_samples == 0) opts_.batch_samples = 1;
}

uint32_t RawDataReader::resolve(std::string_view name, PoseBatch& batch) {
  auto it = index_.find(name);
  if (it != index_.end()) return it->second;
  if (batch.new_entities.empty()) batch.first_new = next_index_;
  Entity e;
  e.name = std::string(name);
  e.cls = class_from_id(name);
  e.kind = "other";
  batch.new_entities.push_back(std::move(e));
  index_.emplace(std::string(name), next_index_);
  last_t_.push_back(-INFINITY);
  return next_index_++;
}

bool RawDataReader::run(const std::function<bool(PoseBatch&)>& sink) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path_.c_str(), "rb"), &std::fclose);
  if (!f) {
    throw Error(Error::Kind::InvalidInput,
                fmt::format("{}: cannot open: {}", path_, std::strerror(errno)));
  }
  const size_t W = opts_.window;
  std::unique_ptr<char[]> buf(new char[W + simdjson::SIMDJSON_PADDING]);
  std::memset(buf.get() + W, 0, simdjson::SIMDJSON_PADDING);
  Hasher hasher;
  od::parser parser;
  parser.threaded = false;  // one core per reader; --jobs parallelises across episodes
  PoseBatch batch;
  batch.samples.reserve(opts_.batch_samples);
  struct Pending {
    uint32_t entity;
    double p[7];
  };
  std::vector<Pending> frame_poses;

  auto emit = [&]() {
    if (batch.samples.empty() && batch.new_entities.empty()) return true;
    bool go = sink(batch);
    batch.clear();
    if (batch.samples.capacity() < opts_.batch_samples) batch.samples.reserve(opts_.batch_samples);
    return go;
  };

  size_t carry = 0;
  uint64_t base = 0;  // file offset of buf[0]
  bool eof = false;
  while (true) {
    size_t want = W - carry, got = 0;
    if (!eof) {
      got = std::fread(buf.get() + carry, 1, want, f.get());
      if (got < want) {
        if (std::ferror(f.get())) {
          throw Error(Error::Kind::InvalidInput,
                      fmt::format("{}: byte {}: read error", path_, base + carry + got));
        }
        eof = true;
      }
      hasher.update(buf.get() + carry, got);
      bytes_ += got;
    }
    const size_t n = carry + got;
    if (n == 0) break;
    // Never end a window inside a UTF-8 sequence: simdjson would call it invalid. JSON's
    // structure is ASCII, so cutting after the last ASCII byte only shortens the carried
    // (incomplete) frame.
    size_t parse_n = n;
    if (!eof) {
      while (parse_n > 0 && static_cast<unsigned char>(buf[parse_n - 1]) >= 0x80) --parse_n;
    }
    size_t consumed = 0;
    size_t first_non_ws = 0;
    while (first_non_ws < parse_n && is_ws(buf[first_non_ws])) ++first_non_ws;
    if (first_non_ws == parse_n) {
      consumed = parse_n;  // only whitespace
    } else {
      od::document_stream stream;
      if (auto e = parser.iterate_many(buf.get(), parse_n, opts_.batch).get(stream)) {
        throw Error(Error::Kind::InvalidInput,
                    fmt::format("{}: byte {}: {}", path_, base, simdjson::error_message(e)));
      }
      size_t docs = 0;
      for (auto it = stream.begin(); it != stream.end(); ++it) {
        size_t doc_off = it.current_index();
        od::document_reference doc;
        if (auto e = (*it).get(doc)) {
          uint64_t off = base + doc_off;
          if (e == simdjson::UTF8_ERROR) {
            std::string_view rest(buf.get() + doc_off, parse_n - doc_off);
            off = base + doc_off + utf8_valid_prefix(rest);
            throw Error(
                Error::Kind::InvalidInput,
                fmt::format("{}: byte {}: invalid UTF-8 (expected UTF-8 text)", path_, off));
          }
          if (e == simdjson::CAPACITY) {
            throw Error(Error::Kind::InvalidInput,
                        fmt::format("{}: byte {}: a frame larger than {} bytes (expected one "
                                    "pose frame per JSON document)",
                                    path_, off, opts_.batch));
          }
          throw Error(Error::Kind::InvalidInput,
                      fmt::format("{}: byte {}: expected a JSON document ({})", path_, off,
                                  simdjson::error_message(e)));
        }
        ++docs;
        Frame fr{path_, buf.get(), base, doc_off, doc};
        od::object obj;
        if (auto e = doc.get_object().get(obj)) fr.fail("a JSON object (one pose frame)", e);
        double t = 0;
        bool have_t = false;
        frame_poses.clear();
        for (auto fres : obj) {
          od::field fld;
          if (auto e = std::move(fres).get(fld)) fr.fail("a complete JSON object", e);
          od::raw_json_string key = fld.key();
          if (key == "timestamp") {
            t = number(fr, fld.value(), "a number for \"timestamp\"");
            have_t = true;
          } else if (key == "actors" || key == "entities") {
            od::array arr;
            if (auto e = fld.value().get_array().get(arr)) fr.fail("an array of actors", e);
            for (auto ares : arr) {
              od::object actor;
              if (auto e = ares.get_object().get(actor)) fr.fail("an actor object", e);
              std::string_view name;
              bool have_name = false;
              unsigned have = 0;
              Pending pp{};
              for (auto afres : actor) {
                od::field af;
                if (auto e = std::move(afres).get(af)) fr.fail("a complete actor object", e);
                od::raw_json_string ak = af.key();
                if (ak == "name" || ak == "id") {
                  if (auto e = af.value().get_string().get(name)) {
                    fr.fail("a string for the actor's \"name\"/\"id\"", e);
                  }
                  have_name = true;
                } else if (ak == "pos" || ak == "loc") {
                  vec(fr, af.value(), false, pp.p, "numbers x, y, z for \"pos\"/\"loc\"");
                  have |= 1;
                } else if (ak == "rot") {
                  double q[4];
                  vec(fr, af.value(), true, q, "numbers x, y, z, w for \"rot\"");
                  pp.p[3] = q[0], pp.p[4] = q[1], pp.p[5] = q[2], pp.p[6] = q[3];
                  have |= 2;
                }
              }
              if (!have_name || name.empty()) fr.fail("an actor with a \"name\" (or \"id\")");
              if (have != 3) {
                fr.fail(fmt::format("\"{}\" for actor '{}'", (have & 1) ? "rot" : "pos", name));
              }
              pp.entity = resolve(name, batch);
              frame_poses.push_back(pp);
            }
          }
        }
        if (!have_t) fr.fail("a number for \"timestamp\"");
        for (const Pending& pp : frame_poses) {
          double& last = last_t_[pp.entity];
          if (t < last) {
            std::string name;
            for (const auto& [k, v] : index_) {
              if (v == pp.entity) name = k;
            }
            throw Error(Error::Kind::InvalidInput,
                        fmt::format("{}: byte {}: timestamp {} of '{}' is earlier than its "
                                    "previous sample at {} (expected non-decreasing timestamps)",
                                    path_, base + doc_off, t, name, last));
          }
          last = t;
          batch.samples.push_back(
              {pp.entity, {t, pp.p[0], pp.p[1], pp.p[2], pp.p[3], pp.p[4], pp.p[5], pp.p[6]}});
        }
        samples_ += frame_poses.size();
        if (batch.samples.size() >= opts_.batch_samples && !emit()) return false;
      }
      size_t trunc = docs == 0 ? parse_n : stream.truncated_bytes();
      if (trunc > parse_n) trunc = parse_n;
      consumed = parse_n - trunc;
    }
    if (eof) {
      size_t rest = consumed;
      while (rest < n && is_ws(buf[rest])) ++rest;
      if (rest < n) {
        throw Error(Error::Kind::InvalidInput,
                    fmt::format("{}: byte {}: truncated frame at the end of the file (expected "
                                "a complete JSON document)",
                                path_, base + rest));
      }
      break;
    }
    if (consumed == 0 && n == W) {
      throw Error(Error::Kind::InvalidInput,
                  fmt::format("{}: byte {}: no complete frame within {} bytes (expected a "
                              "complete JSON document; unbalanced braces?)",
                              path_, base + first_non_ws, W));
    }
    std::memmove(buf.get(), buf.get() + consumed, n - consumed);
    carry = n - consumed;
    base += consumed;
  }
  hash_ = hasher.digest();
  return emit();
}

}  // namespace placekb::ingest
