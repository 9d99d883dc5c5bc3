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
// compared case-insensitively) together with the stored types that have the name as one
// of their words (type_has_word: spoon stands for a kitchen's Spoon, TeaSpoon or
// SpoonSoup without an alias), in name order; empty when the name is unknown.
std::vector<std::string> resolve_type(const Store& store, std::string_view name);

// Whether name is exactly a stored VR type: a placements.type, entities.class or
// models.type (the types resolve_type() returns as themselves).
bool is_stored_type(const Store& store, std::string_view name);

// The distinct types of the stored placements and models, in name order (what `alias
// add` offers when its type is not stored).
std::vector<std::string> placement_types(const Store& store);

// Whether word (compared case-insensitively) is one of the words of type: its local
// name split at case changes (SpoonSoup: spoon, soup; GlassRound; TeaSpoon), digits,
// '_', '-', '.' and spaces; a type written in one case (SPOON, spoon) is one word. The
// rule by which CRAM names, placement classes and default footprints reach types that
// no table names.
bool type_has_word(std::string_view type, std::string_view word);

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
