// docs/architecture.md, checked against the code. Two tables of the document are the source
// of truth, so moving a dependency or a table's SQL means editing the document, in the same
// change:
// - the layers (between `<!-- layers -->` and `<!-- /layers -->`): every `#include "X/..."`
//   of a project folder's source must name a folder its row allows, and every top-level
//   folder with C++ sources has a row (tests/, bench/ and fuzz/ may include anything);
// - the owners (between `<!-- owners -->` and `<!-- /owners -->`): every table that
//   db/schema.cpp creates has a row naming its owner file(s) and the other files whose SQL
//   may name it; SQL anywhere else in the layer folders naming it fails.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Folder -> the folders it may include, from the document's layer table. Each row is
// `| folder | may include |`, the second cell a comma-separated list or a dash.
std::map<std::string, std::set<std::string>> read_layers(const std::string& doc) {
  const auto begin = doc.find("<!-- layers -->");
  const auto end = doc.find("<!-- /layers -->");
  REQUIRE(begin != std::string::npos);
  REQUIRE(end != std::string::npos);
  std::map<std::string, std::set<std::string>> layers;
  std::istringstream rows(doc.substr(begin, end - begin));
  const std::regex row(R"(^\|\s*`?([a-z_]+)/?`?\s*\|\s*([^|]*)\|)");
  const std::regex word(R"([a-z_]+)");
  for (std::string line; std::getline(rows, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, row)) continue;
    if (m[1] == "folder") continue;  // the header row
    std::set<std::string>& allowed = layers[m[1]];
    const std::string cell = m[2];
    for (auto it = std::sregex_iterator(cell.begin(), cell.end(), word);
         it != std::sregex_iterator(); ++it)
      allowed.insert(it->str());
  }
  return layers;
}

struct Violation {
  std::string file;
  int line;
  std::string include;
};

const fs::path kRoot = PLACEKB_SOURCE_DIR;

// Every .h/.cpp below the given top-level folders, as paths relative to the root.
std::vector<fs::path> sources(const std::vector<std::string>& folders) {
  std::vector<fs::path> out;
  for (const auto& f : folders) {
    for (const auto& e : fs::recursive_directory_iterator(kRoot / f)) {
      const auto ext = e.path().extension();
      if (e.is_regular_file() && (ext == ".h" || ext == ".cpp"))
        out.push_back(fs::relative(e.path(), kRoot));
    }
  }
  return out;
}

// One row of the owner table: the tables it is about, their owner file(s), and the other
// files whose SQL may name them.
struct OwnerRow {
  std::set<std::string> owners;
  std::set<std::string> others;
};

// The backticked words of a cell.
std::vector<std::string> backticked(const std::string& cell) {
  std::vector<std::string> out;
  const std::regex tick("`([^`]+)`");
  for (auto it = std::sregex_iterator(cell.begin(), cell.end(), tick); it != std::sregex_iterator();
       ++it)
    out.push_back((*it)[1]);
  return out;
}

// Table -> its row, from the document's owner table: `| tables | owner files | other files
// | why |`, tables and files (`folder/file.cpp`) backticked, a dash for no other file.
std::map<std::string, OwnerRow> read_owners(const std::string& doc) {
  const auto begin = doc.find("<!-- owners -->");
  const auto end = doc.find("<!-- /owners -->");
  REQUIRE(begin != std::string::npos);
  REQUIRE(end != std::string::npos);
  std::map<std::string, OwnerRow> owners;
  std::istringstream rows(doc.substr(begin, end - begin));
  for (std::string line; std::getline(rows, line);) {
    if (!line.starts_with("| `")) continue;  // the header, its rule, anything but a row
    std::vector<std::string> cells;
    std::istringstream cs(line.substr(1));
    for (std::string cell; std::getline(cs, cell, '|');) cells.push_back(cell);
    INFO("owner row: " << line);
    REQUIRE(cells.size() >= 3);
    OwnerRow row;
    // Files are the backticked words with a slash; the rest of a cell is prose.
    for (const auto& f : backticked(cells[1]))
      if (f.find('/') != std::string::npos) row.owners.insert(f);
    for (const auto& f : backticked(cells[2]))
      if (f.find('/') != std::string::npos) row.others.insert(f);
    CHECK(!row.owners.empty());
    for (const auto& t : backticked(cells[0])) {
      CHECK(owners.count(t) == 0);  // one row per table
      owners[t] = row;
    }
  }
  return owners;
}

// The tables db/schema.cpp creates.
std::set<std::string> schema_tables() {
  const std::string schema = read_file(kRoot / "db/schema.cpp");
  const std::regex create(R"(CREATE\s+TABLE\s+(IF\s+NOT\s+EXISTS\s+)?([a-z_]+))");
  std::set<std::string> out;
  for (auto it = std::sregex_iterator(schema.begin(), schema.end(), create);
       it != std::sregex_iterator(); ++it)
    out.insert((*it)[2]);
  return out;
}

// SQL naming a table: (file, table, the match) for each source of the given folders.
struct SqlUse {
  std::string file;
  std::string table;
  std::string text;
};
std::vector<SqlUse> sql_uses(const std::vector<std::string>& folders) {
  const std::regex sql(R"re(\b(FROM|JOIN|INTO|UPDATE)\s+([a-z_]+)\b)re");
  std::vector<SqlUse> out;
  for (const auto& file : sources(folders)) {
    if (file == "db/schema.cpp") continue;  // it defines them all
    const std::string text = read_file(kRoot / file);
    for (std::sregex_iterator it(text.begin(), text.end(), sql), end; it != end; ++it)
      out.push_back({file.string(), (*it)[2], it->str()});
  }
  return out;
}

std::vector<std::string> layer_folders() {
  std::vector<std::string> out;
  for (const auto& [f, _] : read_layers(read_file(kRoot / "docs/architecture.md")))
    if (fs::is_directory(kRoot / f)) out.push_back(f);
  return out;
}

}  // namespace

TEST_CASE("every #include follows the layers of docs/architecture.md", "[architecture]") {
  const fs::path src = PLACEKB_SOURCE_DIR;
  const auto layers = read_layers(read_file(src / "docs/architecture.md"));
  // Every top-level folder with C++ sources is a layer, except the three that may include
  // anything: a new folder is written into the table before its code is checked.
  const std::set<std::string> anything = {"tests", "bench", "fuzz"};
  for (const auto& e : fs::directory_iterator(src)) {
    const std::string name = e.path().filename().string();
    // Build trees (build/, build-asan/, build-fuzz/, ...) hold generated sources, not layers.
    if (!e.is_directory() || name.starts_with(".") || anything.count(name) ||
        fs::exists(e.path() / "CMakeCache.txt"))
      continue;
    bool has_sources = false;
    for (const auto& f : fs::recursive_directory_iterator(e.path())) {
      const auto ext = f.path().extension();
      if (f.is_regular_file() && (ext == ".h" || ext == ".cpp")) has_sources = true;
    }
    INFO("folder " << name << "/ has C++ sources but no row in the layer table");
    if (has_sources) CHECK(layers.count(name) == 1);
  }
  for (const char* f : {"base", "db", "learner", "prolog", "cli", "ros", "generator"})
    REQUIRE(layers.count(f) == 1);

  const std::regex include(R"(^\s*#\s*include\s*"([a-z_]+)/[^"]+")");
  std::vector<Violation> bad;
  int checked = 0;
  for (const auto& [folder, allowed] : layers) {
    if (!fs::is_directory(src / folder)) continue;
    for (const auto& e : fs::recursive_directory_iterator(src / folder)) {
      const auto ext = e.path().extension();
      if (ext != ".cpp" && ext != ".h") continue;
      std::ifstream in(e.path());
      int n = 0;
      for (std::string line; std::getline(in, line);) {
        ++n;
        std::smatch m;
        if (!std::regex_search(line, m, include)) continue;
        const std::string target = m[1];
        if (!layers.count(target)) continue;  // not a project folder (e.g. catch2/)
        ++checked;
        if (target != folder && !allowed.count(target))
          bad.push_back({fs::relative(e.path(), src).string(), n, line});
      }
    }
  }
  CHECK(checked > 100);  // the walk saw the tree, not an empty directory
  for (const auto& v : bad) UNSCOPED_INFO(fmt::format("{}:{}: {}", v.file, v.line, v.include));
  CHECK(bad.empty());
}

TEST_CASE("the layer table itself has no cycle", "[architecture]") {
  const auto layers = read_layers(read_file(fs::path(PLACEKB_SOURCE_DIR) / "docs/architecture.md"));
  // Depth-first search for a back edge.
  std::map<std::string, int> state;  // 0 new, 1 on the stack, 2 done
  std::vector<std::string> cycle;
  std::function<bool(const std::string&)> visit = [&](const std::string& f) {
    state[f] = 1;
    for (const auto& g : layers.at(f)) {
      if (!layers.count(g)) continue;
      if (state[g] == 1 || (state[g] == 0 && visit(g))) {
        cycle.push_back(g);
        return true;
      }
    }
    state[f] = 2;
    return false;
  };
  for (const auto& [f, _] : layers)
    if (state[f] == 0 && visit(f)) cycle.push_back(f);
  INFO(fmt::format("cycle through {}", fmt::join(cycle, " <- ")));
  CHECK(cycle.empty());
}

TEST_CASE("every table of db/schema.cpp has a row in the owner table", "[architecture]") {
  const auto owners = read_owners(read_file(kRoot / "docs/architecture.md"));
  const auto tables = schema_tables();
  CHECK(tables.size() > 10);  // the pattern saw the schema
  for (const auto& t : tables) {
    INFO("table " << t << " is created by db/schema.cpp but has no owner row");
    CHECK(owners.count(t) == 1);
  }
  for (const auto& [t, row] : owners) {
    INFO("owner row for " << t);
    CHECK(tables.count(t) == 1);  // a row for a table that no longer exists is stale
    for (const auto& f : row.owners) {
      INFO(f);
      CHECK(fs::is_regular_file(kRoot / f));
    }
    for (const auto& f : row.others) {
      INFO(f);
      CHECK(fs::is_regular_file(kRoot / f));
    }
  }
}

TEST_CASE("a table with an owner is read and written by the files its row names only",
          "[architecture]") {
  const auto owners = read_owners(read_file(kRoot / "docs/architecture.md"));
  const auto folders = layer_folders();
  // The check covers every folder of the layer table, ros/ and generator/ too.
  for (const char* f : {"ros", "generator", "cli", "prolog"})
    REQUIRE(std::find(folders.begin(), folders.end(), f) != folders.end());
  std::map<std::string, std::set<std::string>> named;  // table -> files whose SQL names it
  for (const auto& use : sql_uses(folders)) {
    auto row = owners.find(use.table);
    if (row == owners.end()) continue;  // a word after FROM that is no table (prose, CTEs)
    named[use.table].insert(use.file);
    INFO(use.file << ": " << use.text);
    CHECK((row->second.owners.count(use.file) + row->second.others.count(use.file)) == 1);
  }
  // The owner is the module that reads and writes its table; one whose SQL never names it
  // (the table moved, the row did not) is stale, and so is an "other" file that no longer
  // names it.
  for (const auto& [t, row] : owners) {
    for (const auto& f : row.owners) {
      INFO(t << ": owner " << f << " has no SQL naming it");
      CHECK(named[t].count(f) == 1);
    }
    for (const auto& f : row.others) {
      INFO(t << ": " << f << " is listed but its SQL does not name it");
      CHECK(named[t].count(f) == 1);
    }
  }
}

TEST_CASE("every file of learner/ and prolog/ is named in docs/architecture.md", "[architecture]") {
  // The document says what each file of the two folders that grew most is for; a new file
  // is written into it when it is made. A file counts as named when the document has it in
  // backticks by its stem (`seats`), its name (`seats.cpp`) or its path (`learner/seats`).
  const std::string doc = read_file(kRoot / "docs/architecture.md");
  for (const char* folder : {"learner", "prolog"}) {
    for (const auto& e : fs::directory_iterator(kRoot / folder)) {
      const auto ext = e.path().extension();
      if (!e.is_regular_file() || (ext != ".h" && ext != ".cpp" && ext != ".pl")) continue;
      const std::string stem = e.path().stem().string(), name = e.path().filename().string();
      const std::string path = std::string(folder) + "/" + stem;
      const bool named = doc.find("`" + stem + "`") != std::string::npos ||
                         doc.find("`" + name + "`") != std::string::npos ||
                         doc.find("`" + path) != std::string::npos;
      INFO(folder << "/" << name << " is not named in docs/architecture.md");
      CHECK(named);
    }
  }
}
