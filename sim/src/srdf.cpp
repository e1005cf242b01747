#include "sim/srdf.hpp"

#include <fmt/format.h>
#include <tinyxml2.h>

#include <stdexcept>

namespace sim {

bool Srdf::collision_disabled(const std::string& a, const std::string& b) const {
  return disabled_pairs.count(a < b ? std::pair{a, b} : std::pair{b, a}) > 0;
}

Srdf load_srdf(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS)
    throw std::runtime_error(fmt::format("{}: {}", path, doc.ErrorStr()));
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw std::runtime_error(fmt::format("{}: no <robot> element", path));
  Srdf s;
  s.source = path;
  for (auto* e = robot->FirstChildElement("disable_collisions"); e; e = e->NextSiblingElement("disable_collisions")) {
    const char* a = e->Attribute("link1");
    const char* b = e->Attribute("link2");
    if (!a || !b)
      throw std::runtime_error(fmt::format("{}: line {}: <disable_collisions> needs link1 and link2", path, e->GetLineNum()));
    std::string sa = a, sb = b;
    s.disabled_pairs.insert(sa < sb ? std::pair{sa, sb} : std::pair{sb, sa});
  }
  for (auto* g = robot->FirstChildElement("group_state"); g; g = g->NextSiblingElement("group_state")) {
    const char* name = g->Attribute("name");
    if (!name) throw std::runtime_error(fmt::format("{}: line {}: <group_state> without name", path, g->GetLineNum()));
    auto& posture = s.postures[name];
    for (auto* j = g->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const char* jn = j->Attribute("name");
      const char* val = j->Attribute("value");
      if (!jn || !val)
        throw std::runtime_error(fmt::format("{}: line {}: group_state '{}': <joint> needs name and value", path, j->GetLineNum(), name));
      posture[jn] = val;
    }
  }
  return s;
}

}  // namespace sim
