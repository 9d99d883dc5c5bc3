// The in-process side of bench/ros.sh: the answer placekb-ros gives (ros/answers.h),
// timed per call without ROS, on the same requests as the rospy client sends.
//
//   placekb-ros-bench --db FILE [-n N]
// prints one JSON object per line: {"what": ..., "n": N, "p50_us": ..., "p99_us": ...}.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ros/answers.h"

using namespace placekb;

int main(int argc, char** argv) {
  std::string db;
  int n = 20000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--db")
      db = argv[i + 1];
    else if (a == "-n")
      n = std::atoi(argv[i + 1]);
  }
  if (db.empty() || n <= 0) {
    std::fputs("usage: placekb-ros-bench --db FILE [-n N]\n", stderr);
    return 2;
  }
  try {
    auto answers = ros_node::Answerer::open(db, nullptr);
    ros_node::CostmapRequest none{"SPOON",         {},       {},        {},
                                  "TABLE-SETTING", "THOMAS", "KITCHEN", "rectangular_table",
                                  "IslandArea"};
    ros_node::CostmapRequest placed = none;
    placed.placed_x = {-0.75, -0.68};
    placed.placed_y = {1.06, 1.77};
    placed.placed_types = {"BOWL", "BOWL"};
    for (const auto& [what, req] : {std::pair{"in-process, nothing placed", none},
                                    std::pair{"in-process, 2 placed", placed}}) {
      std::vector<double> us;
      us.reserve(static_cast<size_t>(n));
      size_t sink = 0;
      for (int i = 0; i < n + n / 10; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        auto r = answers->costmap(req);
        const auto t1 = std::chrono::steady_clock::now();
        sink += r.weights.size();
        if (i >= n / 10)  // the first tenth warms up
          us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
      std::sort(us.begin(), us.end());
      auto pct = [&](double p) { return us[static_cast<size_t>(p * (us.size() - 1))]; };
      fmt::print(
          R"({{"what": "{}", "n": {}, "components": {}, "p50_us": {:.2f}, "p99_us": {:.2f}}})"
          "\n",
          what, us.size(), sink / (static_cast<size_t>(n) + n / 10), pct(0.5), pct(0.99));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "placekb-ros-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
