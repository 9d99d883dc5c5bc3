// The layering of docs/architecture.md, read off the sources: which folder may include
// which, and which module writes SQL against the tables that have one owner.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kRoot = PLACEKB_SOURCE_DIR;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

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

TEST_CASE("each folder includes only the folders below it") {
  // base <- db <- {ingest, reasoner, learner} <- {prolog, cli}; the generator uses base.
  const std::map<std::string, std::set<std::string>> allowed = {
      {"base", {"base"}},
      {"db", {"base", "db"}},
      {"ingest", {"base", "db", "ingest"}},
      {"reasoner", {"base", "db", "reasoner"}},
      {"learner", {"base", "db", "learner"}},
      {"generator", {"base", "generator"}},
      {"prolog", {"base", "db", "ingest", "reasoner", "learner", "prolog"}},
      {"cli", {"base", "db", "ingest", "reasoner", "learner", "generator", "cli"}},
  };
  const std::regex include(R"re(#include "([a-z_]+)/)re");
  std::vector<std::string> folders;
  for (const auto& [f, _] : allowed) folders.push_back(f);
  for (const auto& file : sources(folders)) {
    const std::string folder = file.begin()->string();
    const std::string text = read(kRoot / file);
    for (std::sregex_iterator it(text.begin(), text.end(), include), end; it != end; ++it) {
      INFO(file.string() << " includes " << (*it)[1] << "/");
      CHECK(allowed.at(folder).count((*it)[1]) == 1);
    }
  }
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
  };
  const std::regex sql(R"re(\b(FROM|JOIN|INTO|UPDATE)\s+([a-z_]+)\b)re");
  // prolog/learn4pl.cpp still reads models itself; it moves to learner/model.h on its own.
  for (const auto& file : sources({"base", "db", "ingest", "reasoner", "learner", "cli"})) {
    if (file == "db/schema.cpp") continue;
    const std::string text = read(kRoot / file);
    for (std::sregex_iterator it(text.begin(), text.end(), sql), end; it != end; ++it) {
      auto owner = owners.find((*it)[2]);
      if (owner == owners.end()) continue;
      INFO(file.string() << ": " << it->str());
      CHECK(owner->second.count(file.string()) == 1);
    }
  }
}
