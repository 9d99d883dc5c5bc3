// The few JSON writing helpers the CLI's --json outputs share. Output is built with fmt;
// there is no JSON writer in the project's dependencies (simdjson only parses).
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <string>
#include <string_view>

namespace placekb::cli {

// s as a JSON string literal: quotes, backslashes and control characters escaped.
inline std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          out += fmt::format("\\u{:04x}", c);
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

// A number, or null when absent or not finite (JSON has no NaN or infinity).
inline std::string json_number(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? fmt::format("{}", *v) : "null";
}

}  // namespace placekb::cli
