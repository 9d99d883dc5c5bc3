// The thesis CSV both ways (SPEC §1.4). Expected values come from an independent
// reading of the files in this test (a plain comma split: the thesis file has no
// quotes), never from the reader under test.
#define CATCH_CONFIG_ENABLE_OPTIONAL_STRINGMAKER
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

#include "base/csv.h"
#include "db/store.h"
#include "reasoner/csv.h"
#include "reasoner/placements.h"
#include "tests/test_support.h"

using namespace placekb;
using namespace placekb::reasoner;

namespace {

const std::string kHeader =
    "kitchen_name,human_name,context,object-type,from-location,from-x,from-y,from-orient,"
    "to-location,to-x,to-y,to-orient,arm,table_name";

std::vector<std::vector<std::string>> split_lines(const std::string& text) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> f;
    size_t start = 0;
    for (;;) {
      size_t c = line.find(',', start);
      f.push_back(line.substr(start, c == std::string::npos ? std::string::npos : c - start));
      if (c == std::string::npos) break;
      start = c + 1;
    }
    out.push_back(f);
  }
  return out;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

int64_t count(const db::Store& s, const std::string& sql) {
  auto q = s.prepare(sql);
  REQUIRE(q.step());
  return q.int64(0);
}

bool is_number_column(size_t c) {
  return (c >= 5 && c <= 7) || (c >= 9 && c <= 11);
}

Error::Kind kind_of(const std::function<void()>& f, std::string& msg) {
  try {
    f();
  } catch (const Error& e) {
    msg = e.what();
    return e.kind();
  }
  FAIL("no placekb::Error thrown");
  return Error::Kind::Internal;
}

}  // namespace

TEST_CASE("thesis CSV: import then export gives the same 357 rows") {
  auto file = test::shared_file("thesis_placements.csv");
  if (!file) return;
  auto s = db::Store::open(":memory:");
  REQUIRE(import_csv(s, file->string()) == 357);
  CHECK(count(s, "SELECT count(*) FROM placements") == 357);
  CHECK(count(s, "SELECT count(*) FROM placements WHERE complete = 1") == 357);

  std::ostringstream out;
  export_csv(s, out);
  auto original = split_lines(slurp(file->string()));
  auto exported = split_lines(out.str());
  REQUIRE(original.size() == 358);
  REQUIRE(exported.size() == 358);
  CHECK(exported[0] == original[0]);
  for (size_t r = 1; r < original.size(); ++r) {
    INFO("row " << r + 1);
    REQUIRE(exported[r].size() == 14);
    REQUIRE(original[r].size() == 14);
    for (size_t c = 0; c < 14; ++c) {
      INFO("column " << c);
      const auto& a = original[r][c];
      const auto& b = exported[r][c];
      bool a_nil = a.empty() || a == "NIL", b_nil = b.empty() || b == "NIL";
      REQUIRE(a_nil == b_nil);
      if (a_nil) continue;
      if (is_number_column(c))
        CHECK(std::abs(std::strtod(a.c_str(), nullptr) - std::strtod(b.c_str(), nullptr)) <= 5e-6);
      else
        CHECK(a == b);
    }
  }
  // The number format also matches the thesis writer's, so the files are identical.
  CHECK(out.str() == slurp(file->string()));

  SECTION("re-importing the same file is a no-op") {
    const auto r = import_csv_file(s, file->string());
    CHECK(r.status == CsvImport::Status::Unchanged);
    CHECK(r.name == "thesis_placements.csv");
    CHECK(r.rows == 357);
    CHECK(count(s, "SELECT count(*) FROM placements") == 357);
  }
  SECTION("a type filter with an alias") {
    size_t spoons = 0;
    for (size_t r = 1; r < original.size(); ++r)
      spoons += original[r][3] == "SpoonSoup" || original[r][3] == "SpoonDessert";
    REQUIRE(spoons > 0);
    std::ostringstream o;
    export_csv(s, o, {.type = "spoon"});
    CHECK(split_lines(o.str()).size() == spoons + 1);
    CHECK(list_placements(s, {.type = "SPOON"}).size() == spoons);
  }
}

TEST_CASE("CSV import: NIL and empty fields are missing values, kept on export") {
  test::TempDir dir("csv");
  auto path = dir.file("partial.csv");
  write(path, kHeader + "\n" +
                  "K,H,C,Cup,NIL,1.5,2,0.25,IslandArea,,3,NIL,LEFT,t1\n"
                  "K,H,C,Bowl,Drawer,0.1,0.2,0.3,IslandArea,-1,-2,3.14159,NIL,t1\r\n"
                  "\n");
  auto s = db::Store::open(":memory:");
  REQUIRE(import_csv(s, path) == 2);
  auto rows = list_placements(s);
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].source == "partial.csv");
  CHECK(rows[0].source_row == 2);
  CHECK(rows[1].source_row == 3);
  CHECK_FALSE(rows[0].from_location);
  CHECK_FALSE(rows[0].complete);
  CHECK(rows[0].arm == "LEFT");
  CHECK(rows[1].complete);
  CHECK(rows[1].arm == "");
  REQUIRE(rows[1].to);
  CHECK(rows[1].to->x == -1.0);
  CHECK(rows[1].to->yaw == 3.14159);
  CHECK(count(s,
              "SELECT count(*) FROM placements WHERE type = 'Cup' AND from_x = 1.5 AND "
              "from_y = 2 AND to_x IS NULL AND to_y = 3 AND to_yaw IS NULL") == 1);

  std::ostringstream out;
  export_csv(s, out);
  CHECK(out.str() == kHeader + "\n" +
                         "K,H,C,Cup,NIL,1.5,2,0.25,IslandArea,NIL,3,NIL,LEFT,t1\n"
                         "K,H,C,Bowl,Drawer,0.1,0.2,0.3,IslandArea,-1,-2,3.14159,NIL,t1\n");
}

TEST_CASE("CSV import: a bad row names file, line and column, and imports nothing") {
  test::TempDir dir("csv");
  auto path = dir.file("bad.csv");
  write(path, kHeader + "\nK,H,C,Cup,A,1,2,3,B,4,5,6,RIGHT,t\n");
  auto s = db::Store::open(":memory:");
  REQUIRE(import_csv(s, path) == 1);

  // Same base name, now with a bad number on line 3: the earlier rows stay as they were.
  write(path,
        kHeader + "\nK,H,C,Cup,A,1,2,3,B,4,5,6,RIGHT,t\nK,H,C,Cup,A,1x,2,3,B,4,5,6,RIGHT,t\n");
  std::string msg;
  CHECK(kind_of([&] { import_csv(s, path); }, msg) == Error::Kind::InvalidInput);
  CHECK_THAT(msg, Catch::Contains(path + ":3: column from-x: expected a number"));
  CHECK(count(s, "SELECT count(*) FROM placements") == 1);

  write(path, kHeader + "\nK,H,C,Cup,A,1,2,3,B,4,5,6,RIGHT\n");
  CHECK(kind_of([&] { import_csv(s, path); }, msg) == Error::Kind::InvalidInput);
  CHECK_THAT(msg, Catch::Contains(path + ":2: expected 14 fields, found 13"));

  write(path, "kitchen,human\nK,H\n");
  CHECK(kind_of([&] { import_csv(s, path); }, msg) == Error::Kind::InvalidInput);
  CHECK_THAT(msg, Catch::Contains(path + ":1: expected the header"));

  write(path, kHeader + "\nK,H,C,NIL,A,1,2,3,B,4,5,6,RIGHT,t\n");
  CHECK(kind_of([&] { import_csv(s, path); }, msg) == Error::Kind::InvalidInput);
  CHECK_THAT(msg, Catch::Contains(path + ":2: column object-type: expected a value"));

  write(path, kHeader + "\nK,H,C,Cup,A,1,2,3,B,4,5,nan,RIGHT,t\n");
  CHECK(kind_of([&] { import_csv(s, path); }, msg) == Error::Kind::InvalidInput);
  CHECK_THAT(msg, Catch::Contains(path + ":2: column to-orient: expected a number"));

  CHECK(kind_of([&] { import_csv(s, dir.file("absent.csv")); }, msg) == Error::Kind::NotFound);
  CHECK(count(s, "SELECT count(*) FROM placements") == 1);
}

TEST_CASE("CSV records: quotes, doubled quotes, CRLF, multi-line fields") {
  auto recs = parse_csv("a,\"b,c\",\"d\"\"e\"\r\nx,,\"multi\nline\"\n\nlast", "mem");
  REQUIRE(recs.size() == 3);
  CHECK(recs[0].fields == std::vector<std::string>{"a", "b,c", "d\"e"});
  CHECK(recs[0].line == 1);
  CHECK(recs[1].fields == std::vector<std::string>{"x", "", "multi\nline"});
  CHECK(recs[1].line == 2);
  CHECK(recs[2].fields == std::vector<std::string>{"last"});
  CHECK(recs[2].line == 5);
  std::string msg;
  CHECK(kind_of([] { parse_csv("a,\"open\nb", "mem"); }, msg) == Error::Kind::InvalidInput);
  CHECK(msg == "mem:1: unterminated quote");

  // A quoted field round-trips through import and export.
  test::TempDir dir("csv");
  auto path = dir.file("quoted.csv");
  write(path, kHeader + "\nK,H,C,Cup,\"Shelf, top\",1,2,3,B,4,5,6,RIGHT,t\n");
  auto s = db::Store::open(":memory:");
  REQUIRE(import_csv(s, path) == 1);
  CHECK(list_placements(s)[0].from_location == "Shelf, top");
  std::ostringstream out;
  export_csv(s, out);
  CHECK(out.str() == kHeader + "\nK,H,C,Cup,\"Shelf, top\",1,2,3,B,4,5,6,RIGHT,t\n");
}

TEST_CASE("numbers: 5 decimals, no trailing zeros, no negative zero") {
  CHECK(format_number(0.0) == "0");
  CHECK(format_number(-0.0) == "0");
  CHECK(format_number(-0.000001) == "0");
  CHECK(format_number(1.5) == "1.5");
  CHECK(format_number(-0.664) == "-0.664");
  CHECK(format_number(3.14159265) == "3.14159");
  CHECK(format_number(-3.141597) == "-3.1416");
  CHECK(format_number(12.0) == "12");
  CHECK(format_number(0.000049) == "0.00005");
}

TEST_CASE("export: CSV rows first, then extracted ones, incomplete as NIL") {
  auto s = db::Store::open(":memory:");
  s.exec("INSERT INTO episodes(id, name, source_files, content_hash) VALUES (7, 'ep', '[]', 'h')");
  s.exec(
      "INSERT INTO placements(episode_id, source, kitchen, human, context, table_name, object, "
      "type, arm, from_location, from_x, from_y, from_yaw, to_location, complete) VALUES "
      "(7, 'episode', 'K', 'H', 'C', 'T', 'Cup_1', 'Cup', 'RIGHT', 'Drawer_1', 0.123456, "
      "-2, 3.0, NULL, 0)");
  test::TempDir dir("csv");
  auto path = dir.file("z.csv");
  write(path, kHeader + "\nK2,H2,C2,Bowl,A,1,2,3,B,4,5,6,LEFT,t\n");
  REQUIRE(import_csv(s, path) == 1);
  std::ostringstream out;
  export_csv(s, out);
  CHECK(out.str() == kHeader + "\n" + "K2,H2,C2,Bowl,A,1,2,3,B,4,5,6,LEFT,t\n" +
                         "K,H,C,Cup,Drawer_1,0.12346,-2,3,NIL,NIL,NIL,NIL,RIGHT,T\n");
  std::ostringstream only;
  export_csv(s, only, {.episode = "ep"});
  CHECK(split_lines(only.str()).size() == 2);
}

TEST_CASE("CSV import: surface-frame coordinates where the kitchen's surface is known") {
  auto s = db::Store::open(":memory:");
  // IslandArea at (-1, 1) with yaw pi/2 (q = (0, 0, sin pi/4, cos pi/4)).
  auto ins = s.prepare(
      "INSERT INTO surfaces(kitchen, name, x, y, z, qx, qy, qz, qw, sx, sy, sz) "
      "VALUES ('K', 'IslandArea', -1, 1, 0.85, 0, 0, ?1, ?2, 0.8, 2.4, 0.05)");
  ins.bind_all(std::sin(std::numbers::pi / 4), std::cos(std::numbers::pi / 4)).run();
  test::TempDir dir("csv");
  auto path = dir.file("s.csv");
  write(path, kHeader + "\nK,H,C,Cup,Drawer,1,2,3,IslandArea,-0.5,0.8,1.0,RIGHT,t\n");
  REQUIRE(import_csv(s, path) == 1);
  auto p = list_placements(s).at(0);
  CHECK_FALSE(p.from_surface);  // Drawer is not in the surfaces table
  // d = (0.5, -0.2); rotated by -pi/2: (dy, -dx) = (-0.2, -0.5); yaw 1.0 - pi/2.
  REQUIRE(p.to_surface);
  CHECK(p.to_surface->x == Approx(-0.2));
  CHECK(p.to_surface->y == Approx(-0.5));
  CHECK(p.to_surface->yaw == Approx(1.0 - std::numbers::pi / 2));
}

TEST_CASE("CSV imports: a unique name each, identical content a no-op, --replace by name") {
  test::TempDir dir("csv");
  std::filesystem::create_directories(dir.path() / "sub");
  const std::string a = dir.file("p.csv"), b = (dir.path() / "sub/p.csv").string(),
                    c = dir.file("copy.csv");
  write(a, kHeader + "\nK,H,C,Cup,A,1,2,3,B,4,5,6,RIGHT,t\nK,H,C,Cup,A,1,2,3,B,4,5,7,RIGHT,t\n");
  write(b, kHeader + "\nK,H,C,Bowl,A,1,2,3,B,4,5,6,LEFT,t\n");
  write(c, kHeader + "\nK,H,C,Cup,A,1,2,3,B,4,5,6,RIGHT,t\nK,H,C,Cup,A,1,2,3,B,4,5,7,RIGHT,t\n");
  auto s = db::Store::open(":memory:");
  auto r = import_csv_file(s, a);
  CHECK(r.status == CsvImport::Status::Added);
  CHECK(r.name == "p.csv");
  CHECK(r.rows == 2);
  // Another p.csv with other rows: added beside it, under a new name.
  r = import_csv_file(s, b);
  CHECK(r.status == CsvImport::Status::Added);
  CHECK(r.name == "p-2.csv");
  CHECK(r.name_taken_by == "p.csv");
  CHECK(count(s, "SELECT count(*) FROM placements") == 3);
  // The same rows again, under either file name: nothing changes.
  r = import_csv_file(s, c);
  CHECK(r.status == CsvImport::Status::Unchanged);
  CHECK(r.name == "p.csv");
  CHECK(import_csv_file(s, b).status == CsvImport::Status::Unchanged);
  CHECK(count(s, "SELECT count(*) FROM placements") == 3);
  // --replace NAME: that import's rows, and only those.
  r = import_csv_file(s, b, {.replace = "p.csv", .check = {}});
  CHECK(r.status == CsvImport::Status::Replaced);
  CHECK(r.name == "p.csv");
  CHECK(r.replaced_rows == 2);
  CHECK(r.rows == 1);
  const auto imports = db::list_imports(s);
  REQUIRE(imports.size() == 2);
  CHECK(imports[0].name == "p-2.csv");
  CHECK(imports[1].name == "p.csv");
  CHECK(imports[1].rows == 1);
  std::string msg;
  CHECK(kind_of([&] { import_csv_file(s, a, {.replace = "nope.csv", .check = {}}); }, msg) ==
        Error::Kind::NotFound);
  CHECK_THAT(msg, Catch::Contains("no import named 'nope.csv'") && Catch::Contains("p-2.csv"));
  CHECK(count(s, "SELECT count(*) FROM placements") == 2);
}
