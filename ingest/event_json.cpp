#include "ingest/event_json.h"

#include <fmt/format.h>
#include <simdjson.h>

#include <cmath>
#include <optional>
#include <unordered_map>

#include "base/error.h"

namespace placekb::ingest {
namespace od = simdjson::ondemand;
namespace {

const char* type_name(od::json_type t) {
  switch (t) {
    case od::json_type::array:
      return "an array";
    case od::json_type::object:
      return "an object";
    case od::json_type::number:
      return "a number";
    case od::json_type::string:
      return "a string";
    case od::json_type::boolean:
      return "a boolean";
    case od::json_type::null:
      return "null";
  }
  return "something else";
}

// The first string-level error in bytes, found the way simdjson's first stage sees strings
// (a '"' not escaped by an odd run of backslashes opens or closes one), because that stage
// reports UNCLOSED_STRING and UNESCAPED_CHARS without a position.
struct StringError {
  size_t at = 0;        // the byte the message names
  std::string message;  // what is wrong there
};

std::optional<StringError> find_string_error(std::string_view b) {
  bool in = false, escaped = false;
  size_t open = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    const auto c = static_cast<unsigned char>(b[i]);
    if (!in) {
      if (c == '"') in = true, open = i;
      continue;
    }
    if (escaped) {
      escaped = false;
    } else if (c == '\\') {
      escaped = true;
    } else if (c == '"') {
      in = false;
    } else if (c == '\n' || c == '\r') {
      // Most likely its closing quote is missing: name where the string starts.
      return StringError{open,
                         "invalid JSON: the string that starts here is not closed before "
                         "the end of its line (expected a closing '\"')"};
    } else if (c < 0x20) {
      return StringError{i, fmt::format("invalid JSON: an unescaped control character (U+{:04X}) "
                                        "in a string (expected it escaped, e.g. \\t or \\u{:04x})",
                                        c, c)};
    }
  }
  if (in) {
    return StringError{open,
                       "invalid JSON: the string that starts here is never closed (expected "
                       "a closing '\"'; a quote missing earlier can also cause this)"};
  }
  return std::nullopt;
}

// Reads values and turns every failure into "path: byte N: expected ...".
class Reader {
 public:
  Reader(const std::string& path, const simdjson::padded_string& buf)
      : path_(path), base_(buf.data()), size_(buf.size()) {}

  // The document being read: syntax errors take their position from its iterator.
  void attach(od::document* doc) { doc_ = doc; }

  [[noreturn]] void fail_at(size_t off, std::string_view what) const {
    throw Error(Error::Kind::InvalidInput, fmt::format("{}: byte {}: {}", path_, off, what));
  }

  size_t offset(od::value& v) const {
    const char* p = nullptr;
    if (v.current_location().get(p) || p < base_) return size_;
    return static_cast<size_t>(p - base_);
  }

  // Why a get failed: the JSON's actual type, or simdjson's reason for a syntax error.
  std::string found(od::value& v, simdjson::error_code e) const {
    od::json_type t;
    if (e == simdjson::INCORRECT_TYPE && !v.type().get(t))
      return fmt::format(", found {}", type_name(t));
    if (e == simdjson::NUMBER_ERROR) return ", found a number out of range";
    return fmt::format(" ({})", simdjson::error_message(e));
  }

  [[noreturn]] void fail_value(od::value& v, size_t off, std::string_view expected,
                               std::string_view key, simdjson::error_code e) const {
    fail_at(off, fmt::format("expected {} for \"{}\"{}", expected, key, found(v, e)));
  }

  double number(od::value v, std::string_view key) {
    size_t off = offset(v);
    double d;
    auto e = v.get_double().get(d);
    if (e) fail_value(v, off, "a number", key, e);
    if (!std::isfinite(d)) fail_at(off, fmt::format("expected a finite number for \"{}\"", key));
    return d;
  }

  std::string string(od::value v, std::string_view key, size_t* where = nullptr) {
    size_t off = offset(v);
    if (where) *where = off;
    std::string_view s;
    auto e = v.get_string().get(s);
    if (e) fail_value(v, off, "a string", key, e);
    return std::string(s);
  }

  od::object object(od::value v, std::string_view key) {
    size_t off = offset(v);
    od::object o;
    auto e = v.get_object().get(o);
    if (e) fail_value(v, off, "an object", key, e);
    return o;
  }

  od::array array(od::value v, std::string_view key) {
    size_t off = offset(v);
    od::array a;
    auto e = v.get_array().get(a);
    if (e) fail_value(v, off, "an array", key, e);
    return a;
  }

  // Iterates an object's fields: fn(key, value). Syntax errors become located failures.
  template <typename Fn>
  void fields(od::object obj, size_t obj_off, Fn&& fn) {
    for (auto fr : obj) {
      od::field f;
      if (auto e = std::move(fr).get(f)) syntax(e, obj_off);
      std::string_view key;
      if (auto e = f.unescaped_key().get(key)) syntax(e, obj_off);
      std::string k(key);  // the key's buffer is reused by the value's strings
      fn(k, f.value());
    }
  }

  template <typename Fn>
  void elements(od::array arr, size_t arr_off, Fn&& fn) {
    for (auto vr : arr) {
      od::value v;
      if (auto e = std::move(vr).get(v)) syntax(e, arr_off);
      fn(v);
    }
  }

  // A syntax error, at simdjson's position for it: the token the iterator stopped at (a
  // missing comma, a stray bracket), the end of the file for a truncated document, the
  // string's own bytes for errors of the first stage. near is the enclosing value, for
  // errors that have no position of their own.
  [[noreturn]] void syntax(simdjson::error_code e, size_t near) const {
    if (e == simdjson::INCOMPLETE_ARRAY_OR_OBJECT) {
      fail_at(size_,
              "truncated JSON: the file ends inside an object or array (expected the "
              "rest of the document)");
    }
    if (e == simdjson::UNCLOSED_STRING || e == simdjson::UNESCAPED_CHARS) {
      if (auto se = find_string_error({base_, size_})) fail_at(se->at, se->message);
    }
    fail_at(position(near), fmt::format("invalid JSON ({})", simdjson::error_message(e)));
  }

  size_t size() const { return size_; }

 private:
  // The iterator's current token, the end of the file when it is past the last one, near
  // when there is no document yet.
  size_t position(size_t near) const {
    if (!doc_) return near;
    const char* p = nullptr;
    auto e = doc_->current_location().get(p);
    if (e == simdjson::OUT_OF_BOUNDS) return size_;
    if (e || p < base_ || p > base_ + size_) return near;
    return static_cast<size_t>(p - base_);
  }

  const std::string& path_;
  const char* base_;
  size_t size_;
  od::document* doc_ = nullptr;
};

struct Located {
  std::string name;
  size_t off;
};

std::array<double, 3> xyz(Reader& r, od::value v, std::string_view key, bool need_w, double* w) {
  size_t off = r.offset(v);
  std::array<double, 3> out{};
  bool seen[4] = {false, false, false, false};
  r.fields(r.object(v, key), off, [&](const std::string& k, od::value fv) {
    int i = k == "x" ? 0 : k == "y" ? 1 : k == "z" ? 2 : (need_w && k == "w") ? 3 : -1;
    if (i < 0) return;
    double d = r.number(fv, fmt::format("{}.{}", key, k));
    if (i < 3)
      out[i] = d;
    else
      *w = d;
    seen[i] = true;
  });
  for (int i = 0; i < (need_w ? 4 : 3); ++i) {
    if (!seen[i]) r.fail_at(off, fmt::format("expected a number for \"{}.{}\"", key, "xyzw"[i]));
  }
  return out;
}

}  // namespace

JsonLogResult parse_event_json(const std::string& path, std::string_view bytes,
                               const std::string& id, bool lone) {
  JsonLogResult res;
  Episode& ep = res.episode;
  ep.id = id;
  ep.name = id;

  if (size_t valid = utf8_valid_prefix(bytes); valid != bytes.size()) {
    if (lone) return {false, "not UTF-8 text", {}};
    throw Error(Error::Kind::InvalidInput,
                fmt::format("{}: byte {}: invalid UTF-8 (expected UTF-8 text)", path, valid));
  }
  if (bytes.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    if (lone) return {false, "empty", {}};
    throw Error(Error::Kind::InvalidInput,
                fmt::format("{}: byte 0: empty file (expected a JSON object)", path));
  }

  simdjson::padded_string buf(bytes);
  Reader r(path, buf);
  bool format_ok = false;
  // Offsets of the ids events name, for "not declared" errors.
  struct Ref {
    size_t event;
    size_t participant;
    size_t off;
  };
  std::vector<Ref> refs;
  std::vector<Located> entity_ids, event_ids;
  std::vector<size_t> event_end_offs;
  size_t ep_end_off = 0;
  bool has_entities = false, has_events = false;

  try {
    od::parser parser;
    od::document doc;
    if (auto e = parser.iterate(buf).get(doc)) r.syntax(e, 0);
    r.attach(&doc);
    od::object top;
    if (auto e = doc.get_object().get(top)) {
      if (e == simdjson::INCORRECT_TYPE) r.fail_at(0, "expected a JSON object at the top level");
      r.syntax(e, 0);
    }
    r.fields(top, 0, [&](const std::string& k, od::value v) {
      if (k == "format") {
        size_t off;
        std::string f = r.string(v, k, &off);
        if (f != "robcog-events/1") {
          r.fail_at(off, fmt::format("expected \"format\": \"robcog-events/1\", found \"{}\"", f));
        }
        format_ok = true;
      } else if (k == "episode") {
        size_t off;
        ep.name = r.string(v, k, &off);
        if (ep.name.empty()) r.fail_at(off, "expected a non-empty string for \"episode\"");
      } else if (k == "kitchen") {
        ep.kitchen = r.string(v, k);
      } else if (k == "human") {
        ep.human = r.string(v, k);
      } else if (k == "context") {
        ep.context = r.string(v, k);
      } else if (k == "table") {
        ep.table = r.string(v, k);
      } else if (k == "start") {
        ep.start = r.number(v, k);
      } else if (k == "end") {
        ep_end_off = r.offset(v);
        ep.end = r.number(v, k);
      } else if (k == "entities") {
        has_entities = true;
        size_t aoff = r.offset(v);
        r.elements(r.array(v, k), aoff, [&](od::value ev) {
          size_t eoff = r.offset(ev);
          Entity en;
          size_t id_off = eoff;
          bool have_id = false, have_class = false;
          r.fields(r.object(ev, "entities[]"), eoff, [&](const std::string& ek, od::value fv) {
            if (ek == "id") {
              en.name = r.string(fv, "id", &id_off);
              have_id = true;
            } else if (ek == "class") {
              en.cls = r.string(fv, "class");
              have_class = true;
            } else if (ek == "kind") {
              size_t koff;
              en.kind = r.string(fv, "kind", &koff);
              if (en.kind != "object" && en.kind != "surface" && en.kind != "hand" &&
                  en.kind != "camera" && en.kind != "other") {
                r.fail_at(koff, fmt::format("expected one of object, surface, hand, camera, other "
                                            "for \"kind\", found \"{}\"",
                                            en.kind));
              }
            } else if (ek == "pose") {
              size_t poff = r.offset(fv);
              std::array<double, 7> pose{};
              bool have_loc = false, have_rot = false;
              r.fields(r.object(fv, "pose"), poff, [&](const std::string& pk, od::value pv) {
                if (pk == "loc") {
                  auto l = xyz(r, pv, "pose.loc", false, nullptr);
                  pose[0] = l[0], pose[1] = l[1], pose[2] = l[2];
                  have_loc = true;
                } else if (pk == "rot") {
                  double w = 0;
                  auto q = xyz(r, pv, "pose.rot", true, &w);
                  pose[3] = q[0], pose[4] = q[1], pose[5] = q[2], pose[6] = w;
                  have_rot = true;
                }
              });
              if (!have_loc) r.fail_at(poff, "expected an object for \"pose.loc\"");
              if (!have_rot) r.fail_at(poff, "expected an object for \"pose.rot\"");
              en.pose = pose;
            } else if (ek == "size") {
              en.size = xyz(r, fv, "size", false, nullptr);
            }
          });
          if (!have_id || en.name.empty())
            r.fail_at(eoff, "expected a non-empty string for \"id\"");
          if (!have_class) en.cls = class_from_id(en.name);
          entity_ids.push_back({en.name, id_off});
          ep.entities.push_back(std::move(en));
        });
      } else if (k == "events") {
        has_events = true;
        size_t aoff = r.offset(v);
        r.elements(r.array(v, k), aoff, [&](od::value ev) {
          size_t eoff = r.offset(ev);
          Event e;
          size_t id_off = eoff, end_off = eoff;
          bool have_id = false, have_type = false, have_start = false, have_end = false;
          auto add_ref = [&](std::string role, od::value pv, const std::string& key) {
            size_t off;
            std::string name = r.string(pv, key, &off);
            refs.push_back({ep.events.size(), e.participants.size(), off});
            e.participants.push_back({std::move(role), std::move(name)});
          };
          r.fields(r.object(ev, "events[]"), eoff, [&](const std::string& ek, od::value fv) {
            if (ek == "id") {
              e.name = r.string(fv, "id", &id_off);
              have_id = true;
            } else if (ek == "type") {
              e.type = r.string(fv, "type");
              have_type = true;
            } else if (ek == "start") {
              e.start = r.number(fv, "start");
              have_start = true;
            } else if (ek == "end") {
              end_off = r.offset(fv);
              e.end = r.number(fv, "end");
              have_end = true;
            } else if (ek == "taskContext") {
              e.task_context = r.string(fv, "taskContext");
            } else if (ek == "objectActedOn" || ek == "performedBy" || ek == "isSupported" ||
                       ek == "isSupporting") {
              add_ref(ek, fv, ek);
            } else if (ek == "inContact") {
              size_t coff = r.offset(fv);
              r.elements(r.array(fv, ek), coff,
                         [&](od::value cv) { add_ref(ek, cv, "inContact[]"); });
            }
          });
          if (!have_id || e.name.empty()) r.fail_at(eoff, "expected a non-empty string for \"id\"");
          if (!have_type || e.type.empty()) {
            r.fail_at(eoff, fmt::format("event '{}': expected a string for \"type\"", e.name));
          }
          if (!have_start)
            r.fail_at(eoff, fmt::format("event '{}': expected a number for \"start\"", e.name));
          if (!have_end)
            r.fail_at(eoff, fmt::format("event '{}': expected a number for \"end\"", e.name));
          event_ids.push_back({e.name, id_off});
          event_end_offs.push_back(end_off);
          ep.events.push_back(std::move(e));
        });
      }
    });
    // simdjson stops after the top-level object: anything after it would be dropped
    // without a word (a second log pasted on, a stray brace). Whitespace is fine.
    const char* rest = nullptr;
    if (doc.current_location().get(rest) == simdjson::SUCCESS)
      r.fail_at(static_cast<size_t>(rest - buf.data()),
                "expected the end of the file after the top-level object");
  } catch (const Error& e) {
    if (lone && !format_ok)
      return {false, fmt::format("not a robcog-events/1 log ({})", e.what()), {}};
    throw;
  }
  if (lone && !format_ok) return {false, "no \"format\": \"robcog-events/1\"", {}};

  // Ids are unique within the episode, across entities and events.
  std::unordered_map<std::string, size_t> seen;
  std::unordered_map<std::string, size_t> entity_index;
  for (size_t i = 0; i < entity_ids.size(); ++i) {
    auto [it, fresh] = seen.emplace(entity_ids[i].name, entity_ids[i].off);
    if (!fresh) {
      r.fail_at(entity_ids[i].off, fmt::format("duplicate id '{}' (first declared at byte {})",
                                               entity_ids[i].name, it->second));
    }
    entity_index.emplace(entity_ids[i].name, i);
  }
  for (const auto& ev : event_ids) {
    auto [it, fresh] = seen.emplace(ev.name, ev.off);
    if (!fresh) {
      r.fail_at(ev.off,
                fmt::format("duplicate id '{}' (first declared at byte {})", ev.name, it->second));
    }
  }
  for (const auto& ref : refs) {
    const Event& e = ep.events[ref.event];
    const Participant& p = e.participants[ref.participant];
    if (!entity_index.count(p.entity)) {
      r.fail_at(ref.off, fmt::format("event '{}' names '{}' as {}, which is not declared under "
                                     "\"entities\" (expected a declared entity id)",
                                     e.name, p.entity, p.role));
    }
  }
  for (size_t i = 0; i < ep.events.size(); ++i) {
    const Event& e = ep.events[i];
    if (e.end < e.start) {
      r.fail_at(event_end_offs[i],
                fmt::format("event '{}' ends before it starts (start {}, end {}; expected end >= "
                            "start)",
                            e.name, e.start, e.end));
    }
  }
  if (ep.start && ep.end && *ep.end < *ep.start) {
    r.fail_at(ep_end_off, fmt::format("the episode ends before it starts (start {}, end {}; "
                                      "expected end >= start)",
                                      *ep.start, *ep.end));
  }
  // A file named like an event log is one (SPEC §11): without its two arrays it is
  // malformed, not an episode with no time span.
  if (!has_entities || !has_events) {
    throw Error(Error::Kind::InvalidInput,
                fmt::format("{}: byte 0: no {} (an event log needs \"entities\" and \"events\" "
                            "arrays, even when empty)",
                            path,
                            !has_entities && !has_events ? "\"entities\" and no \"events\""
                            : !has_entities              ? "\"entities\""
                                                         : "\"events\""));
  }
  return res;
}

}  // namespace placekb::ingest
