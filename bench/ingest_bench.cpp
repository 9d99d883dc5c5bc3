// Ingest benchmark helpers (driven by bench/ingest.sh; not a Google Benchmark suite).
//
//   ingest_bench gen DIR MEGABYTES   writes DIR/EventData_bench.json and a legacy-form
//                                    DIR/RawData_bench.json of about MEGABYTES, one frame
//                                    per line; prints the number of pose samples
//   ingest_bench raw N DB [indexed]  the baseline: inserts N pose rows (episode, entity, t,
//                                    x..qw) through ONE prepared INSERT, one row per sample,
//                                    in one transaction, with the store's pragmas; prints
//                                    rows per wall second and per CPU second. "indexed" adds the
//                                    (entity, t) index a row-per-sample layout needs for "latest
//                                    sample <= t".
#include <fmt/format.h>
#include <sqlite3.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace {

int gen(const std::string& dir, double megabytes) {
  std::filesystem::create_directories(dir);
  constexpr int kActors = 60;  // a kitchen's movable actors; ~20 move in each frame
  std::vector<std::string> names;
  const char* classes[] = {"Cup",
                           "BowlLarge",
                           "SpoonSoup",
                           "KnifeTable",
                           "PlateClassic28",
                           "GlassRound",
                           "JaNougatBits",
                           "BaerenMarkeFrischeAlpenmilch38"};
  std::mt19937_64 rng(42);
  for (int i = 0; i < kActors; ++i) {
    names.push_back(
        fmt::format("{}_{:04x}", classes[i % 8], static_cast<unsigned>(rng() & 0xffff)));
  }
  {
    std::string log = R"({"format": "robcog-events/1", "episode": "bench", "entities": [)";
    for (int i = 0; i < kActors / 2; ++i) {  // half declared; the rest become kind other
      log +=
          fmt::format(R"({}{{"id": "{}", "class": "{}"}})", i ? "," : "", names[i], classes[i % 8]);
    }
    log += R"(], "events": []})";
    FILE* f = std::fopen((dir + "/EventData_bench.json").c_str(), "wb");
    std::fwrite(log.data(), 1, log.size(), f);
    std::fclose(f);
  }
  FILE* f = std::fopen((dir + "/RawData_bench.json").c_str(), "wb");
  if (!f) return 1;
  const uint64_t target = static_cast<uint64_t>(megabytes * 1024 * 1024);
  uint64_t bytes = 0, samples = 0;
  std::string line;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (uint64_t k = 0; bytes < target; ++k) {
    double t = 0.016 * static_cast<double>(k);
    line = fmt::format(R"({{"timestamp":{:.6f},"actors":[)", t);
    bool first = true;
    for (int i = 0; i < kActors; ++i) {
      if ((i + k) % 3 != 0) continue;  // an actor is logged only when it moves
      double a = 0.001 * static_cast<double>(k) + i;
      line += fmt::format(
          R"({}{{"name":"{}","pos":{{"x":{:.6f},"y":{:.6f},"z":{:.6f}}},"rot":{{"w":{:.6f},"x":{:.6f},"y":{:.6f},"z":{:.6f}}}}})",
          first ? "" : ",", names[i], std::cos(a) * 150.0, std::sin(a) * 150.0, 85.0 + u(rng),
          std::cos(a / 2), 0.0, 0.0, std::sin(a / 2));
      first = false;
      ++samples;
    }
    line += "]}\n";
    std::fwrite(line.data(), 1, line.size(), f);
    bytes += line.size();
  }
  std::fclose(f);
  fmt::print("{}\n", samples);
  return 0;
}

void check(int rc, sqlite3* db, const char* what) {
  if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW) {
    fmt::print(stderr, "{}: {}\n", what, sqlite3_errmsg(db));
    std::exit(1);
  }
}

int raw(uint64_t n, const std::string& path, bool indexed) {
  std::filesystem::remove(path);
  sqlite3* db = nullptr;
  check(sqlite3_open(path.c_str(), &db), db, "open");
  const char* setup =
      "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;"
      "CREATE TABLE pose_samples(episode INTEGER NOT NULL, entity INTEGER NOT NULL, t REAL NOT "
      "NULL, x REAL, y REAL, z REAL, qx REAL, qy REAL, qz REAL, qw REAL);";
  check(sqlite3_exec(db, setup, nullptr, nullptr, nullptr), db, "setup");
  if (indexed) {
    check(sqlite3_exec(db, "CREATE INDEX samples_by_entity_t ON pose_samples(entity, t)", nullptr,
                       nullptr, nullptr),
          db, "index");
  }
  sqlite3_stmt* ins = nullptr;
  check(sqlite3_prepare_v2(db, "INSERT INTO pose_samples VALUES (?,?,?,?,?,?,?,?,?,?)", -1, &ins,
                           nullptr),
        db, "prepare");
  auto cpu = [] {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  };
  double c0 = cpu();
  auto t0 = std::chrono::steady_clock::now();
  check(sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), db, "begin");
  constexpr int kActors = 20;
  for (uint64_t i = 0; i < n; ++i) {
    double t = 0.016 * static_cast<double>(i / kActors);
    double a = 0.001 * static_cast<double>(i);
    sqlite3_bind_int64(ins, 1, 1);
    sqlite3_bind_int64(ins, 2, static_cast<sqlite3_int64>(i % kActors));
    sqlite3_bind_double(ins, 3, t);
    sqlite3_bind_double(ins, 4, std::cos(a) * 150.0);
    sqlite3_bind_double(ins, 5, std::sin(a) * 150.0);
    sqlite3_bind_double(ins, 6, 85.0);
    sqlite3_bind_double(ins, 7, 0.0);
    sqlite3_bind_double(ins, 8, 0.0);
    sqlite3_bind_double(ins, 9, std::sin(a / 2));
    sqlite3_bind_double(ins, 10, std::cos(a / 2));
    check(sqlite3_step(ins), db, "insert");
    sqlite3_reset(ins);
  }
  check(sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr), db, "commit");
  sqlite3_finalize(ins);
  sqlite3_close(db);  // includes the WAL checkpoint, as placekb's run does
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double cpu_secs = cpu() - c0;
  // rows per wall second, rows per CPU second (user + sys)
  fmt::print("{:.0f} {:.0f}\n", static_cast<double>(n) / secs, static_cast<double>(n) / cpu_secs);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> a(argv + 1, argv + argc);
  if (a.size() == 3 && a[0] == "gen") return gen(a[1], std::stod(a[2]));
  if ((a.size() == 3 || a.size() == 4) && a[0] == "raw") {
    return raw(std::stoull(a[1]), a[2], a.size() == 4 && a[3] == "indexed");
  }
  fmt::print(stderr, "usage: ingest_bench gen DIR MEGABYTES | raw N DB [indexed]\n");
  return 2;
}
