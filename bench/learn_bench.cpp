// Learner benchmarks, compared with bench/baselines/learn_sklearn.py by bench/learn.sh.
// Data come from files the script writes ($PLACEKB_BENCH_DIR/p10k.txt, p1m.txt) and the
// thesis CSV ($PLACEKB_THESIS_CSV), so both sides fit the same points. Counters carry the
// per-k results (silhouette scores, mean log-likelihoods) for the script to compare.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "db/store.h"
#include "learner/gmm.h"
#include "learner/kmeans.h"
#include "learner/learn.h"
#include "learner/silhouette.h"
#include "reasoner/csv.h"

namespace {

using namespace placekb;

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

const learner::Points& points(const std::string& file) {
  static std::map<std::string, learner::Points> cache;
  auto it = cache.find(file);
  if (it != cache.end()) return it->second;
  std::ifstream f(env_or("PLACEKB_BENCH_DIR", "/tmp/placekb_learn_bench") + "/" + file);
  std::vector<double> v;
  double x;
  while (f >> x) v.push_back(x);
  learner::Points X(static_cast<Eigen::Index>(v.size() / 2), 2);
  for (Eigen::Index i = 0; i < X.rows(); ++i) X.row(i) << v[2 * i], v[2 * i + 1];
  return cache.emplace(file, std::move(X)).first->second;
}

void BM_LearnThesis(benchmark::State& state) {
  auto store = db::Store::open(":memory:");
  reasoner::import_csv(store, env_or("PLACEKB_THESIS_CSV", "../shared/data/thesis_placements.csv"));
  learner::LearnOptions o;
  o.force = true;  // refit every model each time: fit time, not fingerprint reuse
  int models = 0;
  for (auto _ : state) models = learner::learn(store, o).refit;
  state.counters["models"] = models;
}
BENCHMARK(BM_LearnThesis)->Unit(benchmark::kMillisecond);

// The thesis models alone (SPEC §4), as the 2020 pipeline learned them.
void BM_LearnThesisModelsOnly(benchmark::State& state) {
  auto store = db::Store::open(":memory:");
  reasoner::import_csv(store, env_or("PLACEKB_THESIS_CSV", "../shared/data/thesis_placements.csv"));
  learner::LearnOptions o;
  o.force = true;
  o.arrangement = false;
  int models = 0;
  for (auto _ : state) models = learner::learn(store, o).refit;
  state.counters["models"] = models;
}
BENCHMARK(BM_LearnThesisModelsOnly)->Unit(benchmark::kMillisecond);

void BM_KMeansSilhouette10k(benchmark::State& state) {
  const auto& X = points("p10k.txt");
  if (X.rows() == 0) return state.SkipWithError("p10k.txt missing (run bench/learn.sh)");
  std::vector<double> scores(7);
  for (auto _ : state) {
    for (int k = 2; k <= 6; ++k) {
      learner::KMeansResult km = learner::kmeans(X, k, {});
      scores[static_cast<size_t>(k)] = learner::silhouette_score(X, km.labels);
    }
  }
  for (int k = 2; k <= 6; ++k)
    state.counters[fmt::format("sil{}", k)] = scores[static_cast<size_t>(k)];
}
BENCHMARK(BM_KMeansSilhouette10k)->Unit(benchmark::kMillisecond);

void BM_Gmm1M(benchmark::State& state) {
  const auto& X = points("p1m.txt");
  if (X.rows() == 0) return state.SkipWithError("p1m.txt missing (run bench/learn.sh)");
  std::vector<double> ll(7), iters(7);
  std::vector<std::vector<int>> init(7);
  for (auto _ : state) {
    for (int k = 2; k <= 6; ++k) {
      // fit_gmm(X, k) spelled out, to keep the initial labels for the baseline.
      learner::KMeansOptions ko;
      ko.n_init = 1;
      init[static_cast<size_t>(k)] = learner::kmeans(X, k, ko).labels;
      learner::GmmFit f = learner::fit_gmm(X, init[static_cast<size_t>(k)], k, {});
      ll[static_cast<size_t>(k)] = f.mean_log_likelihood;
      iters[static_cast<size_t>(k)] = f.n_iter;
    }
  }
  for (int k = 2; k <= 6; ++k) {
    std::ofstream f(
        fmt::format("{}/init{}.txt", env_or("PLACEKB_BENCH_DIR", "/tmp/placekb_learn_bench"), k));
    for (int l : init[static_cast<size_t>(k)]) f << l << '\n';
    state.counters[fmt::format("ll{}", k)] = ll[static_cast<size_t>(k)];
    state.counters[fmt::format("it{}", k)] = iters[static_cast<size_t>(k)];
  }
}
BENCHMARK(BM_Gmm1M)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
