#include "reasoner/csv.h"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include "base/geometry.h"

namespace placekb::reasoner {

namespace {

constexpr std::array<std::string_view, 14> kColumns = {
    "kitchen_name", "human_name", "context",     "object-type", "from-location",
    "from-x",       "from-y",     "from-orient", "to-location", "to-x",
    "to-y",         "to-orient",  "arm",         "table_name"};

bool missing(std::string_view f) {
  return f.empty() || f == "NIL";
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace

std::vector<CsvRecord> parse_csv(std::string_view text, std::string_view name) {
  std::vector<CsvRecord> out;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 byte order mark
  size_t i = 0, line = 1;
  while (i < text.size()) {
    CsvRecord rec;
    rec.line = line;
    std::string field;
    bool has_content = false;  // any character or quote seen on this record
    for (;;) {
      if (i == text.size()) {
        rec.fields.push_back(std::move(field));
        break;
      }
      char c = text[i];
      if (c == '"' && field.empty()) {
        // A quoted field: runs to the closing quote, "" is a literal quote.
        has_content = true;
        size_t open_line = line;
        ++i;
        for (;;) {
          if (i == text.size())
            throw Error(Error::Kind::InvalidInput,
                        fmt::format("{}:{}: unterminated quote", name, open_line));
          char d = text[i++];
          if (d == '"') {
            if (i < text.size() && text[i] == '"') {
              field += '"';
              ++i;
            } else {
              break;
            }
          } else {
            if (d == '\n') ++line;
            field += d;
          }
        }
        continue;
      }
      if (c == ',') {
        has_content = true;
        rec.fields.push_back(std::move(field));
        field.clear();
        ++i;
        continue;
      }
      if (c == '\r' || c == '\n') {
        if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
        ++i;
        ++line;
        rec.fields.push_back(std::move(field));
        break;
      }
      has_content = true;
      field += c;
      ++i;
    }
    // A blank line is no record (the thesis file and most writers end with a newline).
    if (!has_content && rec.fields.size() == 1 && rec.fields[0].empty()) continue;
    out.push_back(std::move(rec));
  }
  return out;
}

std::string format_number(double v) {
  std::string s = fmt::format("{:.5f}", v);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

size_t import_csv(const db::Store& store, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Error::Kind::NotFound, fmt::format("{}: cannot open", path));
  std::stringstream buf;
  buf << in.rdbuf();
  std::string text = buf.str();
  auto records = parse_csv(text, path);

  if (records.empty())
    throw Error(Error::Kind::InvalidInput,
                fmt::format("{}:1: expected the header {}", path, kCsvHeader));
  {
    const auto& h = records.front().fields;
    bool ok = h.size() == kColumns.size();
    for (size_t c = 0; ok && c < h.size(); ++c) ok = trim(h[c]) == kColumns[c];
    if (!ok)
      throw Error(Error::Kind::InvalidInput, fmt::format("{}:{}: expected the header {}", path,
                                                         records.front().line, kCsvHeader));
  }

  std::string source = std::filesystem::path(path).filename().string();
  db::Transaction scope(store);
  auto del = store.prepare("DELETE FROM placements WHERE episode_id IS NULL AND source = ?1");
  del.bind(1, source).run();
  auto ins = store.prepare(R"sql(
    INSERT INTO placements(episode_id, source, source_row, kitchen, human, context, type,
      from_location, from_x, from_y, from_yaw, to_location, to_x, to_y, to_yaw, arm,
      table_name, complete, from_sx, from_sy, from_syaw, to_sx, to_sy, to_syaw)
    VALUES (NULL, ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17,
      ?18, ?19, ?20, ?21, ?22, ?23))sql");
  auto surface =
      store.prepare("SELECT x, y, qx, qy, qz, qw FROM surfaces WHERE kitchen = ?1 AND name = ?2");
  // The pose in the frame of the named surface, where the kitchen's surface is known.
  auto relative = [&](std::string_view kitchen, const std::optional<std::string>& loc,
                      const std::optional<double>& x, const std::optional<double>& y,
                      const std::optional<double>& yaw) -> std::optional<Pose2D> {
    if (!loc || !x || !y || !yaw) return std::nullopt;
    surface.reset();
    surface.bind_all(kitchen, *loc);
    if (!surface.step()) return std::nullopt;
    Pose2D sp{
        surface.real(0), surface.real(1),
        yaw_from_quaternion(surface.real(2), surface.real(3), surface.real(4), surface.real(5))};
    return to_surface_frame({*x, *y, *yaw}, sp);
  };

  size_t n = 0;
  for (size_t r = 1; r < records.size(); ++r) {
    const auto& rec = records[r];
    const auto& f = rec.fields;
    if (f.size() != kColumns.size())
      throw Error(Error::Kind::InvalidInput,
                  fmt::format("{}:{}: expected {} fields, found {}", path, rec.line,
                              kColumns.size(), f.size()));
    auto required = [&](size_t c) {
      if (missing(f[c]))
        throw Error(Error::Kind::InvalidInput,
                    fmt::format("{}:{}: column {}: expected a value", path, rec.line, kColumns[c]));
      return std::string_view(f[c]);
    };
    auto text_or_null = [&](size_t c) {
      return missing(f[c]) ? std::optional<std::string>() : std::optional<std::string>(f[c]);
    };
    auto number = [&](size_t c) -> std::optional<double> {
      std::string_view s = trim(f[c]);
      if (missing(s)) return std::nullopt;
      if (s.front() == '+') s.remove_prefix(1);
      double v = 0;
      auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v))
        throw Error(Error::Kind::InvalidInput,
                    fmt::format("{}:{}: column {}: expected a number, found '{}'", path, rec.line,
                                kColumns[c], f[c]));
      return v;
    };

    std::array<std::optional<double>, 6> nums = {number(5), number(6),  number(7),
                                                 number(9), number(10), number(11)};
    auto from_loc = text_or_null(4), to_loc = text_or_null(8);
    bool complete = from_loc && to_loc;
    for (const auto& v : nums) complete = complete && v.has_value();

    ins.reset();
    ins.bind_all(source, static_cast<int64_t>(rec.line), required(0), required(1), required(2),
                 required(3), from_loc, nums[0], nums[1], nums[2], to_loc, nums[3], nums[4],
                 nums[5], text_or_null(12), required(13), complete ? 1 : 0);
    auto bind_rel = [&](int first, const std::optional<Pose2D>& p) {
      ins.bind(first, p ? std::optional(p->x) : std::nullopt)
          .bind(first + 1, p ? std::optional(p->y) : std::nullopt)
          .bind(first + 2, p ? std::optional(p->yaw) : std::nullopt);
    };
    bind_rel(18, relative(f[0], from_loc, nums[0], nums[1], nums[2]));
    bind_rel(21, relative(f[0], to_loc, nums[3], nums[4], nums[5]));
    ins.run();
    ++n;
  }
  scope.commit();
  return n;
}

void export_csv(const db::Store& store, std::ostream& out, const PlacementFilter& filter) {
  out << kCsvHeader << '\n';
  auto stmt = detail::query_placements(store, filter, R"sql(
      p.kitchen, p.human, p.context, p.type, p.from_location, p.from_x, p.from_y, p.from_yaw,
      p.to_location, p.to_x, p.to_y, p.to_yaw, p.arm, p.table_name)sql");
  if (!stmt) return;
  auto& q = *stmt;
  std::string line;
  while (q.step()) {
    line.clear();
    for (int c = 0; c < 14; ++c) {
      if (c) line += ',';
      bool is_number = (c >= 5 && c <= 7) || (c >= 9 && c <= 11);
      if (q.is_null(c))
        line += "NIL";
      else if (is_number)
        line += format_number(q.real(c));
      else if (q.text_view(c).empty())
        line += "NIL";
      else
        line += csv_field(q.text_view(c));
    }
    line += '\n';
    out << line;
  }
}

}  // namespace placekb::reasoner
