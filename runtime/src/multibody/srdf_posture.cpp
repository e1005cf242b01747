#include "runtime/multibody/srdf_posture.hpp"

#include <tinyxml2.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace runtime {

VectorXd loadSrdfPosture(const std::string& srdf_path, const std::string& group_state,
                         const std::vector<std::string>& joint_names) {
  auto fail = [&](const std::string& what) { throw std::runtime_error(srdf_path + ": " + what); };
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(srdf_path.c_str()) != tinyxml2::XML_SUCCESS)
    fail(std::string("cannot parse: ") + (doc.ErrorStr() ? doc.ErrorStr() : "unknown error"));
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) fail("no <robot> element");
  const tinyxml2::XMLElement* state = nullptr;
  for (auto* e = robot->FirstChildElement("group_state"); e; e = e->NextSiblingElement("group_state")) {
    const char* n = e->Attribute("name");
    if (n && group_state == n) {
      state = e;
      break;
    }
  }
  if (!state) fail("no <group_state name=\"" + group_state + "\">");
  VectorXd q(static_cast<Eigen::Index>(joint_names.size()));
  for (std::size_t i = 0; i < joint_names.size(); ++i) {
    const tinyxml2::XMLElement* j = nullptr;
    for (auto* e = state->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
      const char* n = e->Attribute("name");
      if (n && joint_names[i] == n) {
        j = e;
        break;
      }
    }
    const std::string where = "group_state \"" + group_state + "\", joint \"" + joint_names[i] + "\"";
    if (!j) fail(where + ": missing");
    const char* value = j->Attribute("value");
    if (!value) fail(where + ": no value attribute");
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(value, &end);
    if (end == value || *end != '\0' || errno != 0 || !std::isfinite(x))
      fail(where + ": value \"" + value + "\" is not a number");
    q[static_cast<Eigen::Index>(i)] = x;
  }
  return q;
}

}  // namespace runtime
