// The type_aliases table: the VR types stored in the logs (BowlLarge) and CRAM's names
// for them (bowl, BOWL), SPEC §6. The thesis mapping is seeded by schema v1 as builtin
// rows; users add their own. This module is the table's only reader and writer.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/store.h"

namespace placekb::db {

// The VR types a name stands for: {name} when it is a stored VR type (placements.type,
// entities.class or models.type, compared exactly), else the alias's types (alias
// compared case-insensitively) in name order; empty when the name is unknown.
std::vector<std::string> resolve_type(const Store& store, std::string_view name);

// Adds ALIAS -> TYPE (idempotent). Error(InvalidArgument) for an empty alias or type.
void add_alias(const Store& store, std::string_view alias, std::string_view type);

// Removes ALIAS -> TYPE, or every type of ALIAS when type is nullopt; builtin rows too.
// Error(NotFound) when nothing matched.
void remove_alias(const Store& store, std::string_view alias,
                  std::optional<std::string_view> type = std::nullopt);

struct Alias {
  std::string alias, type;
  bool builtin;
};
// All aliases, ordered by alias (case-insensitively), then type.
std::vector<Alias> list_aliases(const Store& store);

}  // namespace placekb::db
