// Builds a RobotModel from a URDF (urdfdom) and a YAML options file, validating both.
// Every error is a ModelError whose message names the file and the offending element.
#pragma once

#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "codegen/robot_model.hpp"

namespace codegen {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An operational frame: a URDF link, or a point fixed in a link (a tool tip, a contact point the
// URDF has no link for) given by its translation in that link's axes.
struct FrameOption {
  std::string name;
  std::string parent;  // empty: the frame is the URDF link `name`
  std::array<double, 3> translation{0, 0, 0};
};
struct ContactOption {
  std::string name, frame;
  ContactType type = ContactType::Surface6D;
};
struct ContactSetOption {
  std::string name;
  std::vector<std::string> contacts;
};

struct ModelOptions {
  std::string robot_name;
  bool free_flyer = true;
  std::map<std::string, double> locked_joints;
  std::vector<FrameOption> frames;
  std::vector<ContactOption> contacts;
  std::vector<ContactSetOption> contact_sets;
};

ModelOptions load_options(const std::string& path);
RobotModel load_model(const std::string& urdf_path, const ModelOptions& options);

}  // namespace codegen
