// What every kernel test needs for the robot it is compiled for (ROBOT_HEADER, ROBOT_NS,
// ROBOT_URDF, ROBOT_OPTIONS come from the build): the generated kernels by name, the
// reference on the same inputs, and random valid states.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "codegen/model_loader.hpp"
#include "codegen/reference.hpp"
#include ROBOT_HEADER

namespace robot = ROBOT_NS;

namespace test {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using codegen::support::KernelInfo;

inline const KernelInfo& kernel(const std::string& name) {
  for (const auto& k : robot::kernel_table)
    if (name == k.name) return k;
  throw std::invalid_argument("no generated kernel " + name);
}

// Calls a generated kernel on Eigen arguments (inputs first, then outputs, sized by the table).
inline void call(const std::string& name, const std::vector<const double*>& in, const std::vector<double*>& out) {
  const KernelInfo& k = kernel(name);
  if (static_cast<int>(in.size()) != k.n_inputs || static_cast<int>(out.size()) != k.n_outputs)
    throw std::invalid_argument("wrong argument count for " + name);
  k.call(in.data(), out.data());
}

inline const codegen::Reference& reference() {
  static const codegen::Reference ref(codegen::load_model(ROBOT_URDF, codegen::load_options(ROBOT_OPTIONS)));
  return ref;
}

class States {
 public:
  explicit States(unsigned seed) : rng_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  VectorXd vector(int n, double scale = 1.0) {
    VectorXd x(n);
    for (int i = 0; i < n; ++i) x[i] = uniform(-scale, scale);
    return x;
  }
  // A configuration: unit quaternion, joints inside their limits (continuous: one turn).
  VectorXd q() {
    VectorXd q(robot::nq);
    int offset = 0;
    if (robot::free_flyer) {
      q.head<3>() = vector(3);
      Eigen::Quaterniond quat(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      quat.normalize();
      q.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
      offset = 7;
    }
    for (int j = 0; j < robot::nj; ++j)
      q[offset + j] = robot::joint_bounded[j] ? uniform(robot::joint_lower[j], robot::joint_upper[j]) : uniform(-3.14, 3.14);
    return q;
  }
  VectorXd v() { return vector(robot::nv, 2.0); }
  VectorXd tau() { return vector(robot::nv, 20.0); }

 private:
  std::mt19937 rng_;
};

inline MatrixXd matrix(const VectorXd& data, int rows, int cols) {
  return Eigen::Map<const MatrixXd>(data.data(), rows, cols);
}

// ||a - b||_inf / max(||b||_inf, floor)
inline double relative_error(const VectorXd& a, const VectorXd& b, double floor) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(b.lpNorm<Eigen::Infinity>(), floor);
}

}  // namespace test
