// A tiny fork-join helper for the learner's data-parallel loops (E-step, assignment,
// silhouette rows). Below `min_parallel` items it runs inline: spawning threads costs
// tens of microseconds, which dominates the small fits of real placement data.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace placekb::learner {

// Threads the learner uses for large inputs (the target machine has 2 cores).
inline int learner_threads() {
  unsigned h = std::thread::hardware_concurrency();
  return static_cast<int>(std::clamp(h, 1u, 2u));
}

// Calls fn(begin, end, chunk) for contiguous chunks covering [0, n); chunk is 0-based and
// less than the returned chunk count. fn must only write chunk-private state.
template <typename Fn>
int parallel_chunks(size_t n, size_t min_parallel, Fn&& fn) {
  int t = n >= min_parallel ? learner_threads() : 1;
  if (t <= 1) {
    fn(size_t{0}, n, 0);
    return 1;
  }
  std::vector<std::thread> pool;
  size_t step = (n + static_cast<size_t>(t) - 1) / static_cast<size_t>(t);
  for (int c = 1; c < t; ++c) {
    size_t b = std::min(n, step * static_cast<size_t>(c)), e = std::min(n, b + step);
    pool.emplace_back([&fn, b, e, c] { fn(b, e, c); });
  }
  fn(size_t{0}, std::min(n, step), 0);
  for (auto& th : pool) th.join();
  return t;
}

// Calls fn(i) for every i in [0, n), on learner_threads() threads taking the next i as
// they finish (jobs of uneven size: one type's model choice, one pair's offsets). fn must
// only write state of its own i. The first exception is rethrown after all have stopped.
template <typename Fn>
void parallel_for(size_t n, Fn&& fn) {
  std::atomic<size_t> next{0};
  std::vector<std::exception_ptr> errors(n);
  auto work = [&] {
    for (size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        fn(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int t = 1; t < learner_threads() && static_cast<size_t>(t) < n; ++t)
      pool.emplace_back(work);
    work();
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace placekb::learner
