// An independent library (DART, loading the same URDF) agrees on the mass matrix, gravity and
// bias forces: this catches a parse error that the reference implementation would share.
#include <gtest/gtest.h>

#include "dart_oracle.hpp"
#include "robot_fixture.hpp"

namespace {

using test::call;
using test::MatrixXd;
using test::VectorXd;

TEST(DartAgreement, MassMatrixGravityAndBiasOnRandomStates) {
  const std::vector<std::string> joints(robot::joint_names.begin(), robot::joint_names.end());
  talos::oracles::DartOracle dart(ROBOT_URDF, robot::free_flyer, joints);
  // Our total mass is that of the moving bodies; a fixed base link is part of the world.
  if (robot::free_flyer) {
    EXPECT_NEAR(dart.total_mass(), robot::total_mass, 1e-9 * robot::total_mass);
  }
  test::States s(31);
  double worst[3] = {0, 0, 0};
  for (int t = 0; t < 100; ++t) {
    const VectorXd q = s.q(), v = s.v();
    const talos::oracles::DartDynamics d = dart.compute(q, v);
    MatrixXd M(robot::nv, robot::nv);
    VectorXd g(robot::nv), b(robot::nv);
    call("crba", {q.data()}, {M.data()});
    call("gravity", {q.data()}, {g.data()});
    call("bias", {q.data(), v.data()}, {b.data()});
    const double e[3] = {(M - d.mass_matrix).lpNorm<Eigen::Infinity>() / d.mass_matrix.lpNorm<Eigen::Infinity>(),
                         test::relative_error(g, d.gravity, 1e-12), test::relative_error(b, d.bias, 1e-12)};
    for (int k = 0; k < 3; ++k) worst[k] = std::max(worst[k], e[k]);
  }
  EXPECT_LE(worst[0], 1e-8) << "mass matrix";
  EXPECT_LE(worst[1], 1e-8) << "gravity";
  EXPECT_LE(worst[2], 1e-8) << "bias";
  std::printf("DART agreement (%s): worst relative error M %.1e, g %.1e, b %.1e\n", robot::robot_name, worst[0],
              worst[1], worst[2]);
}

}  // namespace
