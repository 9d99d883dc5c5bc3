// Helpers for the ingest tests: files, row counts and a snapshot of a store's content.
#pragma once

#include <sqlite3.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "db/store.h"
#include "tests/test_support.h"

namespace placekb::test {

inline void write_file(const std::string& path, std::string_view content) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  REQUIRE(out.good());
}

inline int64_t count(const db::Store& s, const std::string& sql) {
  auto q = s.prepare(sql);
  REQUIRE(q.step());
  return q.int64(0);
}

// Every user table's row count and a hash of its rows (all columns but ingested_at, which
// records when and so differs between equal ingests).
struct Snapshot {
  std::map<std::string, std::pair<int64_t, size_t>> tables;
  bool operator==(const Snapshot& o) const { return tables == o.tables; }
};

inline Snapshot snapshot(const db::Store& s) {
  Snapshot snap;
  std::vector<std::string> names;
  {
    auto q = s.prepare(
        "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
        "ORDER BY name");
    while (q.step()) names.push_back(q.text(0));
  }
  for (const auto& t : names) {
    // Table names come from sqlite_master, not from input.
    auto q = s.prepare("SELECT * FROM \"" + t + "\"");
    int64_t n = 0;
    std::vector<std::string> rows;
    int cols = sqlite3_column_count(q.get());
    while (q.step()) {
      ++n;
      std::string all;
      for (int c = 0; c < cols; ++c) {
        if (std::string_view(sqlite3_column_name(q.get(), c)) == "ingested_at") continue;
        auto type = sqlite3_column_type(q.get(), c);
        if (type == SQLITE_BLOB) {
          auto b = q.blob(c);
          all.append(reinterpret_cast<const char*>(b.data()), b.size());
        } else if (type == SQLITE_NULL) {
          all += "<null>";
        } else {
          all += q.text(c);
        }
        all += '\x1f';
      }
      rows.push_back(std::move(all));
    }
    std::sort(rows.begin(), rows.end());  // row order is not content
    std::string all;
    for (const auto& r : rows) all += r + '\x1e';
    snap.tables[t] = {n, std::hash<std::string>{}(all)};
  }
  return snap;
}

inline std::string fresh_db(const TempDir& dir, const std::string& name = "kb.db") {
  return dir.file(name);
}

}  // namespace placekb::test
