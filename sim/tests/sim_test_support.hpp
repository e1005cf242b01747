// Shared set-up of the TALOS simulator tests: the world built from the generator's inputs,
// the half-sitting posture and a deterministic excitation.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <random>

#include "sim/collision_boxes.hpp"
#include "sim/robot_description.hpp"
#include "sim/srdf.hpp"
#include "sim/talos_model.hpp"
#include "sim/world.hpp"

namespace sim_test {

struct TalosInputs {
  sim::talos::DataPaths paths;
  sim::RobotDescription robot = sim::load_robot_description(paths.urdf);
  sim::CollisionBoxes boxes = sim::load_collision_boxes(paths.collision_boxes);
  sim::Srdf srdf = sim::load_srdf(paths.srdf);
  Eigen::VectorXd half_sitting = sim::talos::srdf_posture(srdf, "half_sitting");
};

inline const TalosInputs& inputs() {
  static const TalosInputs in;
  return in;
}

// The free-floating robot: no floor, table, self-collision or joint limits (the reference
// dynamics have none of them).
inline sim::WorldConfig free_floating(double dt) {
  sim::WorldConfig c;
  c.dt = dt;
  c.floor = false;
  c.table.enabled = false;
  c.self_collision = false;
  c.joint_limits = false;
  return c;
}

inline std::unique_ptr<sim::World> make_world(const sim::WorldConfig& cfg) {
  const auto& in = inputs();
  return std::make_unique<sim::World>(in.robot, in.boxes, &in.srdf, cfg, sim::talos::joint_names());
}

// A state near half-sitting with a random base pose and random velocities.
inline void random_state(std::mt19937& rng, Eigen::VectorXd& q, Eigen::VectorXd& v, double vel_scale) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  q = inputs().half_sitting;
  Eigen::Vector4d quat(U(rng), U(rng), U(rng), U(rng) + 2.0);
  q.segment<4>(3) = quat.normalized();
  q.head<3>() += Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.1;
  for (int j = 0; j < sim::talos::nj; ++j) q[7 + j] += 0.1 * U(rng);
  v.resize(sim::talos::nv);
  for (int i = 0; i < sim::talos::nv; ++i) v[i] = vel_scale * U(rng);
}

}  // namespace sim_test
