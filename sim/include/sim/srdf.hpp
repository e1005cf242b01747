// What the simulator reads from the SRDF: the self-collision pairs it disables and named
// postures (group_state), parsed with tinyxml2.
#pragma once
#include <map>
#include <set>
#include <string>
#include <utility>

namespace sim {

struct Srdf {
  std::set<std::pair<std::string, std::string>> disabled_pairs;  // (a, b) with a < b
  std::map<std::string, std::map<std::string, std::string>> postures;  // state -> joint -> value text
  std::string source;  // the file, for errors
  bool collision_disabled(const std::string& a, const std::string& b) const;
};

// Throws std::runtime_error naming the file and the element on malformed input.
Srdf load_srdf(const std::string& path);

}  // namespace sim
