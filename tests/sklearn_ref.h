// Runs tests/sklearn_ref.py (scikit-learn via /usr/bin/python3) on data passed through
// temporary files: the independent implementation the learner tests compare against.
#pragma once

#include <fmt/format.h>
#include <Eigen/Core>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace placekb::test {

inline void write_points(const std::string& path, const Eigen::MatrixX2d& X) {
  std::ofstream f(path);
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    f << fmt::format("{:.17g} {:.17g}\n", X(i, 0), X(i, 1));
}

inline void write_ints(const std::string& path, const std::vector<int>& v) {
  std::ofstream f(path);
  for (int x : v) f << x << "\n";
}

// The whitespace-separated numbers the script printed; fails the test if python fails.
inline std::vector<double> sklearn_ref(const std::string& args) {
  std::string cmd =
      fmt::format("{} {}/tests/sklearn_ref.py {}", PLACEKB_PYTHON, PLACEKB_SOURCE_DIR, args);
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[4096];
  size_t got;
  while ((got = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, got);
  int rc = pclose(p);
  INFO("command: " << cmd << "\noutput: " << out);
  REQUIRE(rc == 0);
  std::istringstream in(out);
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

// Isotropic-ish Gaussian blobs: n_per points around each centre with standard deviation sd.
inline Eigen::MatrixX2d blobs(const std::vector<Eigen::Vector2d>& centres, int n_per, double sd,
                              uint64_t seed, std::vector<int>* truth = nullptr) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, sd);
  Eigen::MatrixX2d X(static_cast<Eigen::Index>(centres.size()) * n_per, 2);
  Eigen::Index r = 0;
  for (size_t c = 0; c < centres.size(); ++c) {
    for (int i = 0; i < n_per; ++i, ++r) {
      X(r, 0) = centres[c].x() + nd(rng);
      X(r, 1) = centres[c].y() + nd(rng);
      if (truth) truth->push_back(static_cast<int>(c));
    }
  }
  return X;
}

}  // namespace placekb::test
