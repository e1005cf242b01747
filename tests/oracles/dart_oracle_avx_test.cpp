// The oracle's header is safe to use from code built with the project's AVX flags, although DART
// and the oracle itself are built for baseline x86-64 (see the ABI note in dart_oracle.hpp).
// This file is compiled with -march=x86-64-v3 on purpose; it includes no DART header.
#include "dart_oracle.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <random>

namespace {

static_assert(EIGEN_DEFAULT_ALIGN_BYTES == 32, "this test is about code built with AVX (see its CMake target)");

TEST(DartOracleFromAvxCode, ComputeAllocatesAndFreesOnTheCallersSide) {
  const std::vector<std::string> joints = {
      "lf_hip_abduction_joint", "lf_hip_flexion_joint", "lf_knee_joint", "lf_foot_slider_joint",
      "rf_hip_abduction_joint", "rf_hip_flexion_joint", "rf_knee_joint",
      "lh_hip_abduction_joint", "lh_hip_flexion_joint", "lh_knee_joint",
      "rh_hip_abduction_joint", "rh_hip_flexion_joint", "rh_knee_joint"};
  talos::oracles::DartOracle oracle(QUADRUPED_URDF_PATH, true, joints);
  const double m = oracle.total_mass();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    Eigen::VectorXd q(oracle.nq()), v(oracle.nv());
    for (int i = 0; i < q.size(); ++i) q[i] = u(rng);
    q.segment<4>(3).normalize();
    for (int i = 0; i < v.size(); ++i) v[i] = u(rng);
    talos::oracles::DartDynamics d = oracle.compute(q, v);  // allocated here, freed here
    const Eigen::Matrix3d R_WB = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).toRotationMatrix();
    const Eigen::Vector3d f_B = R_WB.transpose() * Eigen::Vector3d(0, 0, m * 9.81);
    EXPECT_LT((d.gravity.head<3>() - f_B).norm(), 1e-12 * f_B.norm());
    EXPECT_LT((d.mass_matrix - d.mass_matrix.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(d.mass_matrix).eigenvalues().minCoeff(), 0.0);
    d = oracle.compute(q, 2.0 * v);  // reassign: frees the previous arrays
    EXPECT_EQ(d.bias.size(), oracle.nv());
  }
}

}  // namespace
