// Fault test: 4 `placekb ingest` processes write to one store at once while a swipl
// process queries it from 4 threads. No process sees "database is locked" (or any other
// error), and the final store holds exactly what one sequential ingest of all files gives.
// Readers check that every episode they see is whole (its event count is the reference's),
// so they never observe a half-committed episode.
#include <fmt/format.h>
#include <cstdlib>

#include <fstream>

#include "ingest/ingest.h"
#include "tests/fault_support.h"
#include "tests/ingest_support.h"

using namespace placekb;
using namespace placekb::test;

namespace {

// Four swipl threads enumerate episodes and events until the stop file appears. For each
// episode seen, its event count must be the reference's (a fact per episode in the
// script). Prints "queries N errors M" and the first errors.
const char* kQueryScript = R"pl(
:- use_module(library(placekb)).
:- dynamic error_seen/1, done/1.
worker(Stop) :-
    worker_loop(Stop, 0).
worker_loop(Stop, N) :-
    (   exists_file(Stop), N > 0
    ->  assertz(done(N))
    ;   catch(one_round, E, (assertz(error_seen(E)))),
        N1 is N + 1,
        worker_loop(Stop, N1)
    ).
one_round :-
    forall(ep_inst(Ep),
           ( aggregate_all(count, u_occurs(Ep, _, _, _), Got),
             expected_events(Ep, Want),
             ( Got =:= Want -> true ; throw(partial_episode(Ep, Got, Want)) ) )),
    aggregate_all(count, obj_type(_, _), _).
main([Db, Stop]) :-
    placekb_open(Db, [read_only(true)]),
    numlist(1, 4, Ids),
    maplist([_, T]>>thread_create(worker(Stop), T, []), Ids, Ts),
    maplist([T, S]>>(thread_join(T, S)), Ts, Ss),
    aggregate_all(sum(N), done(N), Q),
    aggregate_all(count, error_seen(_), NE),
    format("queries ~w errors ~w statuses ~w~n", [Q, NE, Ss]),
    forall(limit(5, error_seen(E)), (print_message(error, E), format("error: ~q~n", [E]))).
:- initialization(main, main).
)pl";

}  // namespace

TEST_CASE("4 concurrent ingests and a 4-thread swipl reader: no lock errors, exact counts") {
  TempDir dir("fault_conc");
  std::string gen = dir.file("gen");
  REQUIRE(run({kPlacekbExe, "generate", "--out", gen, "--episodes", "8", "--seed", "3"},
              dir.file("gen.txt")) == 0);
  // Split the episodes over four directories, one ingest process each.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(gen)) {
    auto n = e.path().filename().string();
    if (n.rfind("EventData_", 0) == 0) names.push_back(n.substr(10, n.size() - 15));
  }
  std::sort(names.begin(), names.end());
  REQUIRE(names.size() == 8);
  std::vector<std::string> parts;
  for (int p = 0; p < 4; ++p) {
    parts.push_back(dir.file(fmt::format("part{}", p)));
    std::filesystem::create_directories(parts.back());
  }
  for (size_t i = 0; i < names.size(); ++i)
    for (const char* kind : {"EventData_", "RawData_"}) {
      auto f = std::filesystem::path(gen) / (kind + names[i] + ".json");
      if (std::filesystem::exists(f))
        std::filesystem::copy(f, std::filesystem::path(parts[i % 4]) / f.filename());
    }

  auto ref = db::Store::open(":memory:");
  ingest::ingest_paths(ref, {gen}, {});
  auto reference = episode_counts(ref);
  REQUIRE(reference.size() == 8);

  std::string db = dir.file("kb.db");
  { auto s = db::Store::open(db); }  // created (and migrated) before the reader opens it

  std::string script = dir.file("reader.pl");
  {
    std::ofstream out(script);
    out << kQueryScript;
    for (const auto& [name, c] : reference)
      out << fmt::format("expected_events('{}', {}).\n", name, std::get<1>(c));
  }
  std::string stop = dir.file("stop");
  std::string swipl_out = dir.file("swipl.txt");
  pid_t reader =
      spawn({std::getenv("PLACEKB_SWIPL") ? std::getenv("PLACEKB_SWIPL") : "/usr/bin/swipl", "-q",
             "-p", std::string("library=") + PLACEKB_SOURCE_DIR + "/prolog", "-p",
             std::string("foreign=") + PLACEKB_BUILD_DIR + "/lib", script, db, stop},
            swipl_out);

  std::vector<pid_t> writers;
  for (int p = 0; p < 4; ++p)
    writers.push_back(spawn({kPlacekbExe, "ingest", parts[p], "--db", db},
                            dir.file(fmt::format("ingest{}.txt", p))));
  for (int p = 0; p < 4; ++p) {
    int rc = wait_for(writers[p]);
    std::string text = slurp(dir.file(fmt::format("ingest{}.txt", p)));
    INFO("ingest " << p << " exit " << rc << ": " << text);
    CHECK(rc == 0);
    CHECK(text.find("locked") == std::string::npos);
  }
  { std::ofstream(stop) << "stop\n"; }
  int rc = wait_for(reader);
  std::string text = slurp(swipl_out);
  INFO("swipl exit " << rc << ": " << text);
  CHECK(rc == 0);
  CHECK(text.find("errors 0 statuses [true,true,true,true]") != std::string::npos);
  CHECK(text.find("locked") == std::string::npos);
  fmt::print("fault_concurrency: {}", text);

  auto s = db::Store::open(db, {.read_only = true});
  CHECK(without_placements(episode_counts(s)) == without_placements(reference));
  CHECK(integrity(s) == "ok");
}
