// The robot as rigid bodies for the simulator, built from the URDF (urdfdom) the code generator
// reads. Links joined by fixed joints are merged into one body (masses, centres of mass and
// inertias combined), exactly as the generator merges them, so the simulated bodies and the
// generated model have the same mass distribution; every link keeps its placement in its body
// so frames (soles, camera, wrists) and per-link collision boxes can be located.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <unordered_map>
#include <vector>

namespace sim {

struct Body {
  std::string name;              // the root link of the merged group
  double mass = 0.0;             // kg
  Eigen::Vector3d com;           // centre of mass in the body (root link) frame
  Eigen::Matrix3d inertia;       // about the centre of mass, body axes
};

struct Hinge {
  std::string name;
  int parent = -1, child = -1;   // body indices
  Eigen::Isometry3d X_parent_child0;  // child frame in the parent body frame at q = 0
  Eigen::Vector3d axis;          // unit, child frame
  double lower = 0.0, upper = 0.0, effort = 0.0, velocity = 0.0;
};

struct LinkPlacement {
  int body = -1;
  Eigen::Isometry3d X_body_link = Eigen::Isometry3d::Identity();
};

// A link's <collision> mesh, its file resolved: a package:// URI's path from its last "meshes/"
// on, below the URDF's folder (../shared/models/talos/SOURCE.md); other paths relative to it.
struct CollisionMesh {
  std::string link;
  std::string file;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Isometry3d X_link_mesh = Eigen::Isometry3d::Identity();
};

struct RobotDescription {
  std::string source;            // the URDF it was read from
  std::vector<Body> bodies;      // body 0 is the floating base (the URDF root link)
  std::vector<Hinge> hinges;     // in URDF order; hinges[i].child > hinges[i].parent
  std::unordered_map<std::string, LinkPlacement> links;
  std::vector<CollisionMesh> collision_meshes;  // in URDF order (links with primitives have none)
  double total_mass() const;
  int hinge_index(const std::string& joint_name) const;  // -1 if absent
  const LinkPlacement& link(const std::string& name) const;  // throws naming the link
};

// Throws std::runtime_error naming the file (and the element) on a parse error, a joint type
// other than revolute/fixed, or a revolute joint without limits.
RobotDescription load_robot_description(const std::string& urdf_path);

}  // namespace sim
