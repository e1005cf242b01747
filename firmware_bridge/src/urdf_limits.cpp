// Joint limits straight from the URDF with urdfdom (start-up only).
#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <sstream>

#include "firmware_bridge/bus_config.hpp"

namespace fb {

std::vector<NamedLimits> read_urdf_limits(const std::string& urdf_path) {
  std::ifstream in(urdf_path);
  if (!in) throw ConfigError(fmt::format("{}: cannot open URDF", urdf_path));
  std::stringstream ss;
  ss << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(ss.str());
  if (!model) throw ConfigError(fmt::format("{}: urdfdom could not parse the URDF", urdf_path));
  std::vector<NamedLimits> out;
  for (const auto& [name, joint] : model->joints_) {
    if (joint->type != urdf::Joint::REVOLUTE) continue;
    if (!joint->limits) throw ConfigError(fmt::format("{}: revolute joint '{}' has no <limit>", urdf_path, name));
    out.push_back({name, joint->limits->lower, joint->limits->upper, joint->limits->velocity, joint->limits->effort});
  }
  return out;
}

BridgeConfig load_config(const std::string& yaml_path, const std::string& urdf_path) {
  BridgeConfig cfg = load_config(yaml_path);
  apply_limits(cfg, read_urdf_limits(urdf_path), urdf_path);
  return cfg;
}

}  // namespace fb
