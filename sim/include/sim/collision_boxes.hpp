// Per-link collision boxes (axis-aligned in the link frame) from collision_boxes.yaml.
#pragma once
#include <Eigen/Core>
#include <map>
#include <string>

namespace sim {

struct LinkBox {
  Eigen::Vector3d min, max;  // m, link frame
};

struct CollisionBoxes {
  std::map<std::string, LinkBox> links;
  std::map<std::string, LinkBox> box_variant_overrides;
};

// Throws std::runtime_error naming the file and the field on malformed input (min > max too).
CollisionBoxes load_collision_boxes(const std::string& path);

}  // namespace sim
