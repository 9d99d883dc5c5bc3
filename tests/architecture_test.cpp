// The layering of docs/architecture.md, checked against the code: every `#include "X/..."`
// of a project folder's source must name a folder that the table between the markers
// `<!-- layers -->` and `<!-- /layers -->` allows for it. The table is the source of
// truth, so moving a dependency means editing the document, in the same change.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <catch2/catch.hpp>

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

}  // namespace

TEST_CASE("every #include follows the layers of docs/architecture.md", "[architecture]") {
  const fs::path src = PLACEKB_SOURCE_DIR;
  const auto layers = read_layers(read_file(src / "docs/architecture.md"));
  // The library and program folders; tests, bench and fuzz may include anything.
  for (const char* f :
       {"base", "db", "ingest", "reasoner", "learner", "generator", "prolog", "cli"})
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

TEST_CASE("a table with an owner is read and written by its owner only") {
  // SQL naming a table, outside db/schema.cpp (which defines them all).
  const std::map<std::string, std::set<std::string>> owners = {
      {"surfaces", {"db/surfaces.cpp"}},
      {"type_aliases", {"db/aliases.cpp"}},
      // resolve_type's rule "a stored VR type wins over an alias" probes the types that
      // placements, models and entities hold (db/aliases.cpp).
      {"placements", {"db/placements.cpp", "db/aliases.cpp"}},
      // `placekb stats` sums the chunks' sample counts (the n column, not the layout).
      {"pose_chunks", {"db/poses.cpp", "cli/cmd_stats.cpp"}},
      {"models", {"learner/model.cpp", "db/aliases.cpp"}},
      {"model_components", {"learner/model.cpp"}},
      {"model_relations", {"learner/model.cpp"}},
      // Ontologies (SPEC §9): the reasoner's type matching and placekb_rdf/3 read the
      // closure, the triples and the ontology names.
      {"ontologies", {"db/ontology.cpp", "reasoner/query.cpp"}},
      {"ontology_subclass", {"db/ontology.cpp"}},
      {"class_closure", {"db/ontology.cpp", "reasoner/query.cpp"}},
      {"namespaces", {"db/ontology.cpp"}},
      {"rdf_triples", {"db/ontology.cpp", "reasoner/query.cpp"}},
      {"footprints", {"learner/footprint.cpp"}},
      {"placement_classes", {"learner/arrangement_store.cpp"}},
      {"seats", {"learner/arrangement_store.cpp"}},
      {"arrangement_models", {"learner/arrangement_store.cpp"}},
      {"arrangement_components", {"learner/arrangement_store.cpp"}},
  };
  const std::regex sql(R"re(\b(FROM|JOIN|INTO|UPDATE)\s+([a-z_]+)\b)re");
  for (const auto& file :
       sources({"base", "db", "ingest", "reasoner", "learner", "prolog", "cli"})) {
    if (file == "db/schema.cpp") continue;
    const std::string text = read_file(kRoot / file);
    for (std::sregex_iterator it(text.begin(), text.end(), sql), end; it != end; ++it) {
      auto owner = owners.find((*it)[2]);
      if (owner == owners.end()) continue;
      INFO(file.string() << ": " << it->str());
      CHECK(owner->second.count(file.string()) == 1);
    }
  }
}
