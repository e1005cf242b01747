// The JSON values metrics.json and stance.json write: numbers (null when not finite) and strings.
#pragma once
#include <fmt/format.h>

#include <cmath>
#include <string>

namespace sim::talos {

inline std::string json_number(double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : "null"; }

inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace sim::talos
