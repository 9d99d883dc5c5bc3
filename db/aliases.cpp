#include "db/aliases.h"

#include <fmt/format.h>

namespace placekb::db {

std::vector<std::string> resolve_type(const Store& store, std::string_view name) {
  if (name.empty()) return {};
  // An exact VR type wins over an alias of the same spelling, so a stored type is never
  // shadowed by a user's alias. entities is probed first (indexed by class); placements
  // and models are small.
  auto exact = store.prepare(
      "SELECT EXISTS(SELECT 1 FROM entities WHERE class = ?1) "
      "OR EXISTS(SELECT 1 FROM models WHERE type = ?1) "
      "OR EXISTS(SELECT 1 FROM placements WHERE type = ?1)");
  exact.bind(1, name);
  if (exact.step() && exact.int64(0) != 0) return {std::string(name)};

  std::vector<std::string> out;
  auto q = store.prepare("SELECT DISTINCT type FROM type_aliases WHERE alias = ?1 ORDER BY type");
  q.bind(1, name);
  while (q.step()) out.push_back(q.text(0));
  return out;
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
