// Placement queries on the thesis data (SPEC §5): the component query alone (cached
// engine and a fresh one), the query plus a 1 cm grid over the thesis table, sampling and
// point lookup. The store is built at start-up from ../shared/data/thesis_placements.csv
// ($PLACEKB_THESIS_CSV overrides; import, learn, the IslandArea surface); without the
// file the benchmarks report an error and do not run.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>

#include "db/surfaces.h"
#include "learner/costmap.h"
#include "learner/grid.h"
#include "learner/learn.h"
#include "learner/sampling.h"
#include "reasoner/csv.h"

namespace {

using namespace placekb;
using namespace placekb::learner;

struct Fixture {
  db::Store store = db::Store::open(":memory:");
  Key key;
  bool ok = false;
  Fixture() {
    // $PLACEKB_THESIS_CSV, else ../shared/data next to the source tree.
    const char* env = std::getenv("PLACEKB_THESIS_CSV");
    std::filesystem::path csv = env ? std::filesystem::path(env)
                                    : std::filesystem::path(__FILE__).parent_path() /
                                          "../../shared/data/thesis_placements.csv";
    if (!std::filesystem::exists(csv)) {
      fmt::print(stderr, "SKIPPED: {} is absent\n", csv.string());
      return;
    }
    reasoner::import_csv(store, csv.string());
    learn(store, LearnOptions{});
    set_surface(store, "KITCHEN", "IslandArea", -0.9175, 1.7925, 0.85, 0, 0.805, 2.455, 0.05);
    key = resolve_key(store, {});
    ok = true;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

CostmapQuery spoon_given_bowl() {
  return {"spoon", fixture().key, Role::Destination, {{"bowl", -0.75, 1.06}}, Weights::Learned};
}

void BM_QueryComponents(benchmark::State& st) {
  auto& f = fixture();
  if (!f.ok) return st.SkipWithError("thesis data absent");
  CostmapEngine engine(f.store);
  const auto q = spoon_given_bowl();
  for (auto _ : st) benchmark::DoNotOptimize(engine.query(q));
}
BENCHMARK(BM_QueryComponents);

void BM_QueryComponentsUncached(benchmark::State& st) {
  auto& f = fixture();
  if (!f.ok) return st.SkipWithError("thesis data absent");
  const auto q = spoon_given_bowl();
  for (auto _ : st) benchmark::DoNotOptimize(query_costmap(f.store, q));
}
BENCHMARK(BM_QueryComponentsUncached);

// Every SpoonSoup component, on a 1 cm grid clipped to the thesis table.
void BM_QueryGrid1cm(benchmark::State& st) {
  auto& f = fixture();
  if (!f.ok) return st.SkipWithError("thesis data absent");
  CostmapEngine engine(f.store);
  const CostmapQuery q{"spoon", f.key, Role::Destination, {}, Weights::Learned};
  size_t cells = 0;
  for (auto _ : st) {
    auto cm = engine.query(q);
    auto g = make_grid(cm, 0.01);
    cells = g.values.size();
    benchmark::DoNotOptimize(g.values.data());
  }
  st.counters["cells"] = static_cast<double>(cells);
}
BENCHMARK(BM_QueryGrid1cm)->Unit(benchmark::kMicrosecond);

// The whole thesis table at 1 cm (80 x 245 cells) for the widest model, Cup.
void BM_GridWholeTable1cm(benchmark::State& st) {
  auto& f = fixture();
  if (!f.ok) return st.SkipWithError("thesis data absent");
  CostmapEngine engine(f.store);
  auto cm = engine.query({"Cup", f.key, Role::Destination, {}, Weights::Learned});
  for (auto _ : st) {
    auto g = make_grid_at(cm.components, -1.32, 0.565, 0.01, 81, 246);
    benchmark::DoNotOptimize(g.values.data());
  }
  st.counters["components"] = static_cast<double>(cm.components.size());
}
BENCHMARK(BM_GridWholeTable1cm)->Unit(benchmark::kMicrosecond);

void BM_Sample(benchmark::State& st) {
  auto& f = fixture();
  if (!f.ok) return st.SkipWithError("thesis data absent");
  auto cm = query_costmap(f.store, {"spoon", f.key, Role::Destination, {}, Weights::Learned});
  Sampler s(1);
  for (auto _ : st) benchmark::DoNotOptimize(s.sample(cm.components));
}
BENCHMARK(BM_Sample);

void BM_CostmapValue(benchmark::State& st) {
  auto& f = fixture();
  if (!f.ok) return st.SkipWithError("thesis data absent");
  auto cm = query_costmap(f.store, {"spoon", f.key, Role::Destination, {}, Weights::Learned});
  auto g = make_grid(cm, 0.01);
  double x = -0.7;
  for (auto _ : st) {
    benchmark::DoNotOptimize(costmap_value(cm, g, x, 1.2));
    x += 1e-9;
  }
}
BENCHMARK(BM_CostmapValue);

}  // namespace

BENCHMARK_MAIN();
