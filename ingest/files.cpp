#include "ingest/files.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "base/error.h"
#include "base/output_file.h"

namespace placekb::ingest {
namespace fs = std::filesystem;
namespace {

bool ends_with(const std::string& s, std::string_view suf) {
  return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}
bool starts_with(const std::string& s, std::string_view pre) {
  return s.size() >= pre.size() && s.compare(0, pre.size(), pre) == 0;
}

enum class Role { Event, Raw, Lone, Other };

struct Classified {
  Role role = Role::Other;
  std::string id;
  LogFormat format = LogFormat::Json;
};

Classified classify(const fs::path& p) {
  std::string name = p.filename().string();
  std::string ext = p.extension().string();
  std::string stem = p.stem().string();
  Classified c;
  if (ext != ".json" && ext != ".owl") return c;
  LogFormat fmt = ext == ".owl" ? LogFormat::Owl : LogFormat::Json;
  if (starts_with(stem, "EventData_") && stem.size() > 10) {
    return {Role::Event, stem.substr(10), fmt};
  }
  if (ends_with(stem, "_EventData") && stem.size() > 10) {
    return {Role::Event, stem.substr(0, stem.size() - 10), fmt};
  }
  // USemLog's event data (SPEC §12); its JSON counterpart is no event log of ours.
  if (ext == ".owl" && ends_with(stem, "_ED") && stem.size() > 3) {
    return {Role::Event, stem.substr(0, stem.size() - 3), fmt};
  }
  if (ext == ".json" && starts_with(stem, "RawData_") && stem.size() > 8) {
    return {Role::Raw, stem.substr(8), fmt};
  }
  if (ext == ".json" && ends_with(stem, "_RawData") && stem.size() > 8) {
    return {Role::Raw, stem.substr(0, stem.size() - 8), fmt};
  }
  if (ext == ".json") return {Role::Lone, stem, LogFormat::LoneJson};
  if (ext == ".owl") return {Role::Lone, stem, LogFormat::LoneOwl};
  return c;
}

}  // namespace

Discovery discover(const std::vector<std::string>& paths) {
  std::set<std::string> files;                       // canonical paths, for de-duplication
  std::vector<std::pair<fs::path, size_t>> ordered;  // file, argument index
  Discovery out;
  out.args.resize(paths.size());
  auto add = [&](const fs::path& p, size_t arg) {
    ++out.args[arg].files;
    if (p.extension() == ".csv") ++out.args[arg].csv;
    std::error_code ec;
    auto canon = fs::weakly_canonical(p, ec).string();
    if (ec) canon = p.string();
    if (files.insert(canon).second) ordered.emplace_back(p, arg);
  };
  for (size_t a = 0; a < paths.size(); ++a) {
    const std::string& arg = paths[a];
    fs::path p(arg);
    std::error_code ec;
    auto st = fs::status(p, ec);
    if (ec || !fs::exists(st)) {
      throw Error(Error::Kind::InvalidInput, fmt::format("{}: no such file or directory", arg));
    }
    if (fs::is_directory(st)) {
      out.args[a].directory = true;
      for (auto it = fs::recursive_directory_iterator(
               p, fs::directory_options::skip_permission_denied, ec);
           it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (ec) break;
        // A marker of a directory placekb generated is no log and no news.
        if (it->is_regular_file(ec) && !output::is_marker_name(it->path().filename().string()))
          add(it->path(), a);
      }
      if (ec) {
        throw Error(Error::Kind::InvalidInput, fmt::format("{}: {}", arg, ec.message()));
      }
    } else {
      add(p, a);
    }
  }

  // (directory, id) -> candidate; lone JSONs only count where no named log has the id.
  std::map<std::pair<std::string, std::string>, Candidate> events;
  std::map<std::pair<std::string, std::string>, std::pair<std::string, size_t>> raws;
  std::map<std::pair<std::string, std::string>, std::pair<std::string, LogFormat>> lones;
  std::map<std::pair<std::string, std::string>, size_t> lone_args;
  for (const auto& [p, arg] : ordered) {
    Classified c = classify(p);
    std::string dir = p.parent_path().string();
    auto key = std::make_pair(dir, c.id);
    switch (c.role) {
      case Role::Other:
        out.skipped.push_back(fmt::format(
            "{}: not a RobCoG log{}", p.string(),
            p.extension() == ".csv" ? " (a CSV file: `placekb import-csv` reads those)" : ""));
        break;
      case Role::Event: {
        auto [it, fresh] =
            events.try_emplace(key, Candidate{c.id, p.string(), c.format, {}, arg, std::nullopt});
        if (!fresh) {
          throw Error(Error::Kind::Conflict,
                      fmt::format("{}: two event logs for episode id '{}': {} and {}", dir, c.id,
                                  it->second.event_path, p.string()));
        }
        break;
      }
      case Role::Raw: {
        auto [it, fresh] = raws.try_emplace(key, p.string(), arg);
        if (!fresh) {
          throw Error(Error::Kind::Conflict,
                      fmt::format("{}: two pose streams for episode id '{}': {} and {}", dir, c.id,
                                  it->second.first, p.string()));
        }
        break;
      }
      case Role::Lone:
        if (lones.emplace(key, std::make_pair(p.string(), c.format)).second) {
          lone_args.emplace(key, arg);
        } else {
          out.skipped.push_back(
              fmt::format("{}: not a RobCoG log (a file of the same id '{}' "
                          "comes first)",
                          p.string(), c.id));
        }
        break;
    }
  }
  for (auto& [key, lone] : lones) {
    const auto& [path, format] = lone;
    if (events.count(key)) {
      out.skipped.push_back(fmt::format(
          "{}: not a RobCoG log (episode id '{}' has a named event log)", path, key.second));
      continue;
    }
    events.emplace(key, Candidate{key.second, path, format, {}, lone_args.at(key), std::nullopt});
  }
  for (auto& [key, raw] : raws) {
    const auto& [path, arg] = raw;
    auto it = events.find(key);
    if (it == events.end()) {
      out.skipped.push_back(fmt::format(
          "{}: pose stream without an event log for episode id '{}' (skipped)", path, key.second));
      continue;
    }
    it->second.raw_path = path;
    if (!out.args[arg].directory) it->second.raw_arg = arg;
  }
  // An event log named on its own pairs with the pose stream beside it, as it would in a
  // directory ingest: ingesting the file first and the directory later then agree.
  for (auto& [key, cand] : events) {
    if (!cand.raw_path.empty() || out.args[cand.arg].directory) continue;
    fs::path dir = fs::path(cand.event_path).parent_path();
    for (const std::string& name : {"RawData_" + cand.id + ".json", cand.id + "_RawData.json"}) {
      std::error_code ec;
      fs::path raw = dir / name;
      if (!fs::is_regular_file(raw, ec)) continue;
      cand.raw_path = raw.string();
      out.paired.push_back(
          fmt::format("{} with {} (the pose stream beside it)", cand.event_path, cand.raw_path));
      break;
    }
  }
  for (auto& [key, cand] : events) out.candidates.push_back(std::move(cand));
  std::sort(out.skipped.begin(), out.skipped.end());
  return out;
}

}  // namespace placekb::ingest
