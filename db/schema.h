// The schema as an ordered list of migrations (db/schema.cpp): migration i brings a
// store from PRAGMA user_version i to i + 1. Store::open applies the missing ones.
#pragma once

#include <array>
#include <string_view>

namespace placekb::db {

extern const std::array<std::string_view, 3> kMigrations;

}  // namespace placekb::db
