// reasoner/query in C++ (the floor under the Prolog figures of bench/prolog.sh), and the
// store builder that bench/prolog.sh uses:
//
//   query_bench --make-store FILE   builds FILE: 10 episodes x 10,000 events and 10,000
//                                   entities, plus episode bench_poses whose Obj_0 has
//                                   1,000,000 pose samples (t = 0.01 i)
//   query_bench [benchmark flags]   runs the benchmarks below on a store it builds in /tmp
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "db/poses.h"
#include "reasoner/query.h"

namespace db = placekb::db;
using namespace placekb::reasoner;

namespace {

constexpr int kEpisodes = 10;
constexpr int kPerEpisode = 10000;
constexpr int kSamples = 1000000;
const char* const kTypes[] = {"GraspingSomething", "TouchingSituation", "PlacingSomething",
                              "SupportedBySituation", "OpeningDrawer"};
const char* const kClasses[] = {"Bowl", "Cup", "SpoonSoup", "PlateClassic28", "KnifeTable"};

void make_store(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  auto store = db::Store::open(path);
  db::Transaction tx(store);
  auto ep = store.prepare(
      "INSERT INTO episodes(name, start_time, end_time, source_files, content_hash)"
      " VALUES (?, 0, ?, '[]', ?)");
  auto en = store.prepare("INSERT INTO entities(episode_id, name, class, kind) VALUES (?,?,?,?)");
  auto ev = store.prepare(
      "INSERT INTO events(episode_id, name, type, start_time, end_time) VALUES (?,?,?,?,?)");
  auto pa = store.prepare(
      "INSERT INTO event_participants(event_pk, role, ord, entity_pk) VALUES (?,?,0,?)");
  for (int e = 0; e < kEpisodes; ++e) {
    std::string name = fmt::format("bench_{}", e);
    ep.bind_all(name, static_cast<double>(kPerEpisode), name).run();
    int64_t ep_id = store.last_insert_rowid();
    int64_t first_entity = 0;
    for (int i = 0; i < kPerEpisode; ++i) {
      en.bind_all(ep_id, fmt::format("{}_{}", kClasses[i % 5], i), kClasses[i % 5], "object").run();
      if (i == 0) first_entity = store.last_insert_rowid();
    }
    for (int i = 0; i < kPerEpisode; ++i) {
      ev.bind_all(ep_id, fmt::format("{}_{}", kTypes[i % 5], i), kTypes[i % 5],
                  static_cast<double>(i), i + 0.5)
          .run();
      pa.bind_all(store.last_insert_rowid(), "objectActedOn", first_entity + i).run();
    }
  }
  ep.bind_all("bench_poses", kSamples * 0.01, "bench_poses").run();
  int64_t ep_id = store.last_insert_rowid();
  en.bind_all(ep_id, "Obj_0", "Cup", "object").run();
  int64_t obj = store.last_insert_rowid();
  db::PoseChunkWriter w(store);
  for (int i = 0; i < kSamples; ++i) {
    double t = 0.01 * i;
    w.add(obj, {t, t, -t, 0.8, 0, 0, 0, 1});
  }
  w.flush();
  tx.commit();
}

const std::string& bench_store() {
  static const std::string path = [] {
    std::string p = fmt::format("/tmp/placekb_query_bench_{}.db", getpid());
    make_store(p);
    return p;
  }();
  return path;
}

void BM_EventEnumeration(benchmark::State& state) {
  auto store = db::Store::open(bench_store(), {.read_only = true});
  Session s(store);
  int64_t n = 0;
  for (auto _ : state) {
    EventCursor c(s);
    while (c.next()) {
      benchmark::DoNotOptimize(c.name().data());
      ++n;
    }
  }
  state.SetItemsProcessed(n);
}
BENCHMARK(BM_EventEnumeration)->Unit(benchmark::kMillisecond);

void BM_TypeEnumeration(benchmark::State& state) {
  auto store = db::Store::open(bench_store(), {.read_only = true});
  Session s(store);
  int64_t n = 0;
  for (auto _ : state) {
    TypeCursor c(s);
    while (c.next()) {
      benchmark::DoNotOptimize(c.instance().data());
      ++n;
    }
  }
  state.SetItemsProcessed(n);
}
BENCHMARK(BM_TypeEnumeration)->Unit(benchmark::kMillisecond);

void BM_ActorPose(benchmark::State& state) {
  auto store = db::Store::open(bench_store(), {.read_only = true});
  if (state.range(0)) store.exec("PRAGMA mmap_size = 1073741824");
  PoseQuery q(store);
  uint64_t i = 0;
  for (auto _ : state) {
    double t = static_cast<double>((i++ * 7919) % kSamples) * 0.01 + 0.005;
    benchmark::DoNotOptimize(q.actor_pose("bench_poses", "Obj_0", t));
  }
}
BENCHMARK(BM_ActorPose)->Arg(0)->Arg(1);

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--make-store") {
    try {
      make_store(argv[2]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "query_bench: %s\n", e.what());
      return 1;
    }
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!bench_store().empty()) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(bench_store() + suffix);
  }
  return 0;
}
