// The files a run writes (metrics.json, stance.json, the CSV logs): opened or an error naming
// the path, and their JSON values: numbers (null when not finite), arrays of them and strings.
#pragma once
#include <Eigen/Core>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

namespace sim::talos {

inline std::ofstream open_output(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("{}: cannot write", path));
  return out;
}

inline std::string json_number(double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : "null"; }

// [a, b, ...]: json_number's digits, or (exact) the shortest that read back to the same doubles.
template <class Vector>
std::string json_array(const Vector& v, bool exact = false) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + (exact ? fmt::format("{}", v[i]) : json_number(v[i]));
  return s + "]";
}

inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace sim::talos
