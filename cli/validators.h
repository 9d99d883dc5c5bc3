// CLI11 validators for the numeric options of every subcommand, with readable messages.
// CLI11's own Range prints its bounds with std::to_string (a 300-digit double for
// PositiveNumber) and lets "-1" through to an unsigned option (strtoull wraps it), so the
// options use these instead:
//   --max-components 0   ->  "--max-components: 0 is not an integer in 1..1000"
//   -n -1                ->  "-n: -1 is not an integer in 0..10000000"
//   --resolution nan     ->  "--resolution: nan is not a finite number > 0"
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>

namespace placekb::cli {

namespace detail {

// The whole of s as an integer (a leading '+' allowed), or false.
template <class T>
bool parse_integer(std::string s, T& v) {
  if (!s.empty() && s.front() == '+') s.erase(0, 1);
  if (s.empty() || (std::is_unsigned_v<T> && s.front() == '-')) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

// The whole of s as a finite number, or false.
inline bool parse_finite(const std::string& s, double& v) {
  try {
    size_t used = 0;
    v = std::stod(s, &used);
    return used == s.size() && std::isfinite(v);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace detail

// An integer in [lo, hi]. The option's variable may be any integer type holding the range.
template <class T>
CLI::Validator int_range(T lo, T hi) {
  const std::string what = fmt::format("an integer in {}..{}", lo, hi);
  return CLI::Validator(
      [lo, hi, what](std::string& in) -> std::string {
        T v{};
        if (!detail::parse_integer(in, v) || v < lo || v > hi)
          return fmt::format("{} is not {}", in, what);
        return {};
      },
      fmt::format("INT in {}..{}", lo, hi));
}

// A seed: any integer in 0..2^64-1 (negative ones are refused, not wrapped).
inline CLI::Validator seed_range() {
  return int_range<uint64_t>(0, std::numeric_limits<uint64_t>::max());
}

// A finite number; with `positive` one > 0, with `nonnegative` one >= 0.
inline CLI::Validator finite_number(bool positive = false, bool nonnegative = false) {
  const std::string what = positive      ? "a finite number > 0"
                           : nonnegative ? "a finite number >= 0"
                                         : "a finite number";
  return CLI::Validator(
      [positive, nonnegative, what](std::string& in) -> std::string {
        double v = 0;
        if (!detail::parse_finite(in, v) || (positive && !(v > 0)) || (nonnegative && v < 0))
          return fmt::format("{} is not {}", in, what);
        return {};
      },
      positive      ? "NUMBER > 0"
      : nonnegative ? "NUMBER >= 0"
                    : "NUMBER");
}

inline CLI::Validator positive_number() {
  return finite_number(true, false);
}

// A sampling spread (SPEC §5): a number in (0, 1].
inline CLI::Validator spread_range() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        double v = 0;
        if (!detail::parse_finite(in, v) || !(v > 0 && v <= 1))
          return fmt::format("{} is not a number in (0, 1]", in);
        return {};
      },
      "NUMBER in (0, 1]");
}

// The bounds the subcommands share (learn, evaluate, costmap, sample).
inline constexpr int kMaxComponentsLimit = 1000;
inline constexpr int64_t kMaxSamplesLimit = 10'000'000;

}  // namespace placekb::cli
