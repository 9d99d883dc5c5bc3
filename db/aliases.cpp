#include "db/aliases.h"

#include <cctype>
#include <set>

#include <fmt/format.h>

namespace placekb::db {

bool is_stored_type(const Store& store, std::string_view name) {
  // entities is probed first (indexed by class); placements and models are small.
  auto exact = store.prepare(
      "SELECT EXISTS(SELECT 1 FROM entities WHERE class = ?1) "
      "OR EXISTS(SELECT 1 FROM models WHERE type = ?1) "
      "OR EXISTS(SELECT 1 FROM placements WHERE type = ?1)");
  exact.bind(1, name);
  return exact.step() && exact.int64(0) != 0;
}

std::vector<std::string> placement_types(const Store& store) {
  std::vector<std::string> out;
  auto q = store.prepare("SELECT type FROM placements UNION SELECT type FROM models ORDER BY 1");
  while (q.step()) out.push_back(q.text(0));
  return out;
}

std::vector<std::string> resolve_type(const Store& store, std::string_view name) {
  if (name.empty()) return {};
  // An exact VR type wins over an alias of the same spelling, so a stored type is never
  // shadowed by a user's alias.
  if (is_stored_type(store, name)) return {std::string(name)};

  std::set<std::string> out;
  auto q = store.prepare("SELECT DISTINCT type FROM type_aliases WHERE alias = ?1 ORDER BY type");
  q.bind(1, name);
  while (q.step()) out.insert(q.text(0));
  // Stored types that have the name as a word: another kitchen's names need no alias.
  auto all = store.prepare(
      "SELECT type FROM placements UNION SELECT type FROM models "
      "UNION SELECT class FROM entities WHERE kind = 'object'");
  while (all.step()) {
    const std::string t = all.text(0);
    if (type_has_word(t, name)) out.insert(t);
  }
  return {out.begin(), out.end()};
}

bool type_has_word(std::string_view type, std::string_view word) {
  if (word.empty()) return false;
  if (auto pos = type.find_last_of(":#/"); pos != std::string_view::npos)
    type.remove_prefix(pos + 1);
  auto lower = [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  };
  auto equal = [&](std::string_view w) {
    if (w.size() != word.size()) return false;
    for (size_t i = 0; i < w.size(); ++i)
      if (lower(w[i]) != lower(word[i])) return false;
    return true;
  };
  auto upper = [](char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; };
  auto alpha = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; };
  bool mixed = false;  // a one-case name (SPOON) is one word; case changes split the others
  {
    bool up = false, low = false;
    for (char c : type)
      up = up || upper(c), low = low || std::islower(static_cast<unsigned char>(c));
    mixed = up && low;
  }
  size_t start = 0;
  for (size_t i = 0; i <= type.size(); ++i) {
    const bool end = i == type.size();
    const bool sep = !end && !alpha(type[i]);
    // A new word at an upper-case letter after a lower-case one (SpoonSoup), or at the
    // last upper-case letter of a run followed by a lower-case one (HTMLParser: Parser).
    const bool cut =
        !end && !sep && mixed && i > start && upper(type[i]) &&
        (!upper(type[i - 1]) || (i + 1 < type.size() && !upper(type[i + 1]) && alpha(type[i + 1])));
    if (end || sep || cut) {
      if (i > start && equal(type.substr(start, i - start))) return true;
      start = sep ? i + 1 : i;
    }
  }
  return false;
}

void add_alias(const Store& store, std::string_view alias, std::string_view type) {
  if (alias.empty() || type.empty())
    throw Error(Error::Kind::InvalidArgument, "alias and type must not be empty");
  auto st = store.prepare(
      "INSERT INTO type_aliases(alias, type, builtin) VALUES (?1, ?2, 0) "
      "ON CONFLICT(alias, type) DO NOTHING");
  st.bind_all(alias, type).run();
}

void remove_alias(const Store& store, std::string_view alias,
                  std::optional<std::string_view> type) {
  Statement st;
  if (type) {
    st = store.prepare("DELETE FROM type_aliases WHERE alias = ?1 AND type = ?2");
    st.bind_all(alias, *type);
  } else {
    st = store.prepare("DELETE FROM type_aliases WHERE alias = ?1");
    st.bind(1, alias);
  }
  st.run();
  if (store.changes() == 0) {
    throw Error(Error::Kind::NotFound, type ? fmt::format("no alias {} -> {}", alias, *type)
                                            : fmt::format("no alias {}", alias));
  }
}

std::vector<Alias> list_aliases(const Store& store) {
  std::vector<Alias> out;
  auto q = store.prepare("SELECT alias, type, builtin FROM type_aliases ORDER BY alias, type");
  while (q.step()) out.push_back({q.text(0), q.text(1), q.int64(2) != 0});
  return out;
}

}  // namespace placekb::db
