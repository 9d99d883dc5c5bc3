#include "reasoner/csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <tuple>
#include <vector>

#include "base/csv.h"
#include "base/geometry.h"
#include "base/interrupt.h"
#include "db/surfaces.h"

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

}  // namespace

std::string format_number(double v) {
  std::string s = fmt::format("{:.5f}", v);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

namespace {

// The rows of the file, parsed and checked (no surface frames yet); source unset.
std::vector<db::PlacementRow> parse_rows(const std::string& path) {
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

  std::vector<db::PlacementRow> rows;
  for (size_t r = 1; r < records.size(); ++r) {
    check_interrupt();  // SIGINT/SIGTERM in the CLI: scope rolls the import back
    const auto& rec = records[r];
    const auto& f = rec.fields;
    if (f.size() != kColumns.size())
      throw Error(Error::Kind::InvalidInput,
                  fmt::format("{}:{}: expected {} fields, found {}", path, rec.line,
                              kColumns.size(), f.size()));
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
    // Numbers are checked first, left to right; then the required text columns, the
    // rightmost missing one reported.
    const std::array<std::optional<double>, 6> nums = {number(5), number(6),  number(7),
                                                       number(9), number(10), number(11)};
    for (size_t c : {13, 3, 2, 1, 0}) {
      if (missing(f[c]))
        throw Error(Error::Kind::InvalidInput,
                    fmt::format("{}:{}: column {}: expected a value", path, rec.line, kColumns[c]));
    }

    db::PlacementRow row;
    row.source_row = static_cast<int64_t>(rec.line);
    row.kitchen = f[0];
    row.human = f[1];
    row.context = f[2];
    row.type = f[3];
    row.table = f[13];
    row.arm = text_or_null(12);
    row.from = {text_or_null(4), nums[0], nums[1], nums[2], {}, {}, {}, {}};
    row.to = {text_or_null(8), nums[3], nums[4], nums[5], {}, {}, {}, {}};
    row.complete = row.from.location && row.to.location;
    for (const auto& v : nums) row.complete = row.complete && v.has_value();
    rows.push_back(std::move(row));
  }
  return rows;
}

// Equal as CSV rows: the line and the fourteen fields (not the derived surface frames).
bool same_csv_row(const db::PlacementRow& a, const db::PlacementRow& b) {
  auto end = [](const db::PlacementRow::End& e) { return std::tie(e.location, e.x, e.y, e.yaw); };
  return a.source_row == b.source_row && a.kitchen == b.kitchen && a.human == b.human &&
         a.context == b.context && a.type == b.type && a.table == b.table && a.arm == b.arm &&
         end(a.from) == end(b.from) && end(a.to) == end(b.to);
}

bool same_rows(const std::vector<db::PlacementRow>& a, const std::vector<db::PlacementRow>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), same_csv_row);
}

// "a.csv (357 placements), b.csv (10 placements)", or "none".
std::string import_list(const std::vector<db::ImportSummary>& imports) {
  std::string out;
  for (const auto& i : imports)
    out += fmt::format("{}{} ({} placements)", out.empty() ? "" : ", ", i.name, i.rows);
  return out.empty() ? "none" : out;
}

// The base name, or the first free "stem-K.ext" (K = 2, 3, ...) when it is taken.
std::string free_name(const std::string& base, const std::vector<db::ImportSummary>& imports) {
  auto taken = [&](const std::string& n) {
    return n == "episode" ||
           std::any_of(imports.begin(), imports.end(), [&](const auto& i) { return i.name == n; });
  };
  if (!taken(base)) return base;
  const std::filesystem::path p(base);
  const std::string stem = p.stem().string(), ext = p.extension().string();
  for (int k = 2;; ++k) {
    std::string n = fmt::format("{}-{}{}", stem.empty() ? base : stem, k, stem.empty() ? "" : ext);
    if (!taken(n)) return n;
  }
}

void insert_rows(const db::Store& store, std::vector<db::PlacementRow>& rows,
                 const std::string& name) {
  for (db::PlacementRow& row : rows) {
    row.source = name;
    for (db::PlacementRow::End* e : {&row.from, &row.to}) {
      // The pose in the frame of the location's surface, where the kitchen's surface is
      // known (db/surfaces.h: by the location's name).
      if (!e->location || !e->x || !e->y || !e->yaw) continue;
      if (auto sp = db::surface_pose(store, row.kitchen, *e->location)) {
        const Pose2D rel = to_surface_frame({*e->x, *e->y, *e->yaw}, *sp);
        e->sx = rel.x;
        e->sy = rel.y;
        e->syaw = rel.yaw;
      }
    }
    db::insert_placement(store, row);
  }
}

}  // namespace

CsvImport import_csv_file(const db::Store& store, const std::string& path,
                          const CsvImportOptions& options) {
  std::vector<db::PlacementRow> rows = parse_rows(path);
  CsvImport out;
  db::Transaction scope(store);
  const auto imports = db::list_imports(store);
  if (options.replace) {
    const auto it = std::find_if(imports.begin(), imports.end(),
                                 [&](const auto& i) { return i.name == *options.replace; });
    if (it == imports.end())
      throw Error(Error::Kind::NotFound,
                  fmt::format("no import named '{}' to replace (imports: {})", *options.replace,
                              import_list(imports)));
    out.name = it->name;
    if (same_rows(rows, db::imported_rows(store, it->name))) {
      out.status = CsvImport::Status::Unchanged;
      out.rows = rows.size();
      return out;
    }
    out.status = CsvImport::Status::Replaced;
    out.replaced_rows = static_cast<size_t>(db::delete_imported_placements(store, it->name));
  } else {
    for (const auto& i : imports) {
      if (static_cast<size_t>(i.rows) != rows.size()) continue;
      if (same_rows(rows, db::imported_rows(store, i.name))) {
        out.status = CsvImport::Status::Unchanged;
        out.name = i.name;
        out.rows = rows.size();
        return out;
      }
    }
    if (rows.empty()) return out;  // nothing to import, no import made
    const std::string base = std::filesystem::path(path).filename().string();
    out.name = free_name(base, imports);
    if (out.name != base) out.name_taken_by = base;
  }
  if (options.check) options.check(rows);
  insert_rows(store, rows, out.name);
  scope.commit();
  out.rows = rows.size();
  return out;
}

size_t import_csv(const db::Store& store, const std::string& path) {
  return import_csv_file(store, path).rows;
}

void export_csv(const db::Store& store, std::ostream& out, const db::PlacementFilter& filter) {
  out << kCsvHeader << '\n';
  std::string line;
  auto text = [&](std::string_view v) { line += v.empty() ? std::string("NIL") : csv_field(v); };
  auto opt_text = [&](const std::optional<std::string>& v) { text(v ? *v : std::string()); };
  auto number = [&](const std::optional<double>& v) {
    line += v ? format_number(*v) : std::string("NIL");
  };
  db::for_each_placement(store, filter, [&](const db::PlacementRow& r) {
    line.clear();
    for (const std::string* v : {&r.kitchen, &r.human, &r.context, &r.type}) {
      text(*v);
      line += ',';
    }
    for (const db::PlacementRow::End* e : {&r.from, &r.to}) {
      opt_text(e->location);
      for (const auto* v : {&e->x, &e->y, &e->yaw}) {
        line += ',';
        number(*v);
      }
      line += ',';
    }
    opt_text(r.arm);
    line += ',';
    text(r.table);
    line += '\n';
    out << line;
  });
}

}  // namespace placekb::reasoner
