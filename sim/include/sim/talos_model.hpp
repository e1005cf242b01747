// The TALOS binding of the simulator: the generated model's joint order and dimensions, the
// default data paths (URDF, SRDF, collision boxes: the generator's inputs), and SRDF postures as
// generated-model configurations.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "robots/talos/kernels.hpp"
#include "sim/srdf.hpp"

namespace sim::talos {

inline constexpr int nq = robots::talos::nq, nv = robots::talos::nv, nj = robots::talos::nj;

// The build's inputs: the URDF the kernels were generated from, and ../shared's SRDF and boxes.
std::string default_urdf_path();
std::string default_srdf_path();
std::string default_collision_boxes_path();

struct DataPaths {
  std::string urdf = default_urdf_path();
  std::string srdf = default_srdf_path();
  std::string collision_boxes = default_collision_boxes_path();
};

std::vector<std::string> joint_names();  // the kernels' joint order

// q (nq) of an SRDF group_state: root_joint "x y z qx qy qz qw", absent joints at 0.
// Throws naming the file, the state and the joint on a missing state or bad value.
Eigen::VectorXd srdf_posture(const Srdf& srdf, const std::string& state);

// Base height that puts the lower sole at z = 0 (for starting a scenario standing).
double sole_height(const Eigen::VectorXd& q);

// Index of an operational frame in the kernels' order; throws naming an unknown frame.
int frame_index(const std::string& name);

// The generated operational frame of a contact (options.yaml); throws naming an unknown contact.
std::string contact_frame(const std::string& contact);

// Position of operational frame `point` in the axes of operational frame `frame`, both fixed on
// one body (e.g. the gripper tip in the tool frame); throws naming an unknown frame.
Eigen::Vector3d point_in_frame(const std::string& point, const std::string& frame);

}  // namespace sim::talos
