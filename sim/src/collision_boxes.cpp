#include "sim/collision_boxes.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <stdexcept>

namespace sim {
namespace {

Eigen::Vector3d vec3(const YAML::Node& n, const std::string& where) {
  if (!n || !n.IsSequence() || n.size() != 3) throw std::runtime_error(fmt::format("{}: expected [x, y, z]", where));
  return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()};
}

std::map<std::string, LinkBox> boxes(const YAML::Node& n, const std::string& where) {
  std::map<std::string, LinkBox> out;
  if (!n) return out;
  if (!n.IsMap()) throw std::runtime_error(fmt::format("{}: expected a map of link: {{min, max}}", where));
  for (const auto& kv : n) {
    const std::string link = kv.first.as<std::string>();
    const std::string at = fmt::format("{}.{}", where, link);
    LinkBox b{vec3(kv.second["min"], at + ".min"), vec3(kv.second["max"], at + ".max")};
    if ((b.max - b.min).minCoeff() <= 0.0) throw std::runtime_error(fmt::format("{}: min must be below max", at));
    out[link] = b;
  }
  return out;
}

}  // namespace

CollisionBoxes load_collision_boxes(const std::string& path) {
  if (std::filesystem::is_directory(path)) throw std::runtime_error(fmt::format("{}: cannot open file (a folder)", path));
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
  if (!root.IsMap() || !root["links"]) throw std::runtime_error(fmt::format("{}: missing field 'links'", path));
  try {
    return {boxes(root["links"], path + ": links"), boxes(root["box_variant_overrides"], path + ": box_variant_overrides")};
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
}

}  // namespace sim
