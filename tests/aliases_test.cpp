// Type aliases (SPEC §6): the thesis defaults, user aliases, and exact VR types winning.
#include <catch2/catch.hpp>

#include "db/aliases.h"
#include "db/store.h"
#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::db;
using V = std::vector<std::string>;

TEST_CASE("the thesis mapping resolves, case-insensitively") {
  auto s = db::Store::open(":memory:");
  CHECK(resolve_type(s, "bowl") == V{"BowlLarge"});
  CHECK(resolve_type(s, "BOWL") == V{"BowlLarge"});
  CHECK(resolve_type(s, "SPOON") == V{"SpoonDessert", "SpoonSoup"});
  CHECK(resolve_type(s, "knife") == V{"KnifeTable"});
  CHECK(resolve_type(s, "plate") == V{"PlateClassic28"});
  CHECK(resolve_type(s, "cup") == V{"Cup", "GlassRound", "GlassTall"});
  CHECK(resolve_type(s, "breakfast-cereal") ==
        V{"JaNougatBits", "KoellnMuesliCranberry", "KoellnMuesliKnusperHonigNuss"});
  CHECK(resolve_type(s, "MILK") == V{"BaerenMarkeFrischeAlpenmilch38"});
  CHECK(resolve_type(s, "bottle") == V{"HohesCOrange"});
  CHECK(resolve_type(s, "teapot").empty());
  CHECK(resolve_type(s, "").empty());

  auto all = list_aliases(s);
  CHECK(all.size() == 13);  // 1+2+1+1+3+3+1+1 rows in SPEC §6
  for (const auto& a : all) CHECK(a.builtin);
  CHECK(all.front().alias == "BOTTLE");  // ordered by alias
}

TEST_CASE("user aliases can be added and removed") {
  auto s = db::Store::open(":memory:");
  add_alias(s, "teller", "PlateClassic28");
  add_alias(s, "Teller", "PlateClassic28");  // the same alias: idempotent
  add_alias(s, "teller", "PlateSmall");
  CHECK(resolve_type(s, "TELLER") == V{"PlateClassic28", "PlateSmall"});
  size_t user = 0;
  for (const auto& a : list_aliases(s)) user += a.builtin ? 0 : 1;
  CHECK(user == 2);

  remove_alias(s, "teller", "PlateSmall");
  CHECK(resolve_type(s, "teller") == V{"PlateClassic28"});
  remove_alias(s, "TELLER");
  CHECK(resolve_type(s, "teller").empty());
  CHECK_THROWS_AS(remove_alias(s, "teller"), Error);
  CHECK_THROWS_AS(add_alias(s, "", "X"), Error);

  // Users may extend or prune the builtin mapping too.
  add_alias(s, "bowl", "BowlSmall");
  CHECK(resolve_type(s, "bowl") == V{"BowlLarge", "BowlSmall"});
  remove_alias(s, "Bowl", "BowlLarge");
  CHECK(resolve_type(s, "bowl") == V{"BowlSmall"});
}

TEST_CASE("an exact stored VR type wins over an alias of that spelling") {
  auto s = db::Store::open(":memory:");
  // Before any Cup is stored, "Cup" is the CUP alias (matched case-insensitively).
  CHECK(resolve_type(s, "Cup") == V{"Cup", "GlassRound", "GlassTall"});
  s.exec("INSERT INTO episodes(id, name, source_files, content_hash) VALUES (1, 'e', '[]', 'h')");
  s.exec("INSERT INTO entities(episode_id, name, class) VALUES (1, 'Bowl_1', 'Bowl')");
  CHECK(resolve_type(s, "Bowl") == V{"Bowl"});  // the OWL logs' class
  // Exact match is case-sensitive; bowl is the BOWL alias plus the stored types that have
  // bowl as a word (issue 12: another kitchen's names need no alias).
  CHECK(resolve_type(s, "bowl") == V{"Bowl", "BowlLarge"});
  s.exec(
      "INSERT INTO placements(source, kitchen, human, context, table_name, type, complete) "
      "VALUES ('x.csv', 'K', 'H', 'C', 'T', 'Cup', 0)");
  CHECK(resolve_type(s, "Cup") == V{"Cup"});
  s.exec(
      "INSERT INTO models(kitchen, human, context, table_name, type, role, criterion, n, k, "
      "fingerprint) VALUES ('K','H','C','T','Spoon','destination','bic',10,1,'f')");
  CHECK(resolve_type(s, "Spoon") == V{"Spoon"});
  CHECK(resolve_type(s, "spoon") == V{"Spoon", "SpoonDessert", "SpoonSoup"});
}

TEST_CASE("type words: case changes, digits and separators split a type's name") {
  CHECK(type_has_word("SpoonSoup", "spoon"));
  CHECK(type_has_word("SpoonSoup", "SOUP"));
  CHECK(type_has_word("TeaSpoon", "spoon"));
  CHECK(type_has_word("SPOON", "spoon"));  // one case: one word
  CHECK(type_has_word("spoon", "Spoon"));
  CHECK(type_has_word("PlateClassic28", "plate"));
  CHECK(type_has_word("knowrob:Bowl", "bowl"));
  CHECK(type_has_word("http://knowrob.org/kb/knowrob.owl#CupLarge", "cup"));
  CHECK(type_has_word("milk_carton", "carton"));
  CHECK(type_has_word("HTMLBowl", "bowl"));
  CHECK_FALSE(type_has_word("Spoons", "spoon"));
  CHECK_FALSE(type_has_word("Cupboard", "cup"));  // one word
  CHECK_FALSE(type_has_word("BaerenMarkeFrischeAlpenmilch38", "milk"));
  CHECK_FALSE(type_has_word("Bowl", ""));
}

TEST_CASE("a CRAM name also stands for the stored types that have it as a word") {
  test::TempDir dir("aliases");
  auto s = db::Store::open(dir.file("a.db"));
  // Another kitchen's names, stored as placements of a CSV import.
  for (const char* t : {"Spoon", "TeaSpoon", "Mug"}) {
    s.prepare(
         "INSERT INTO placements(source, kitchen, human, context, table_name, type, complete)"
         " VALUES ('k.csv', 'K', 'H', 'C', 'T', ?, 0)")
        .bind_all(t)
        .run();
  }
  CHECK(resolve_type(s, "spoon") == V{"Spoon", "SpoonDessert", "SpoonSoup", "TeaSpoon"});
  CHECK(resolve_type(s, "mug") == V{"Mug"});
  CHECK(resolve_type(s, "Spoon") == V{"Spoon"});  // a stored type exactly
  CHECK(resolve_type(s, "bowl") == V{"BowlLarge"});
}
