// The ODE world against the generated model: the same bodies (mass), the same kinematics
// (operational frames from the simulator's own forward kinematics vs the generated
// frame_placements) and an exact state round trip between the two conventions.
#include <gtest/gtest.h>

#include "robots/talos/kernels.hpp"
#include "sim_test_support.hpp"

namespace {

using namespace sim_test;
namespace rt = robots::talos;

TEST(World, BodiesCarryTheGeneratedModelsMass) {
  EXPECT_NEAR(inputs().robot.total_mass(), rt::total_mass, 1e-9);
  EXPECT_EQ(int(inputs().robot.hinges.size()), rt::nj);
}

TEST(World, StateRoundTripsThroughOde) {
  auto world = make_world(free_floating(1e-3));
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, v, q2(rt::nq), v2(rt::nv);
    random_state(rng, q, v, 1.0);
    world->set_state(q, v);
    world->get_state(q2, v2);
    if (q2.segment<4>(3).dot(q.segment<4>(3)) < 0) q2.segment<4>(3) *= -1.0;
    EXPECT_LT((q2 - q).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_LT((v2 - v).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

TEST(World, FramePlacementsMatchTheGeneratedKinematics) {
  auto world = make_world(free_floating(1e-3));
  std::mt19937 rng(5);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, v;
    random_state(rng, q, v, 0.0);
    world->set_state(q, v);
    double X[12 * rt::n_frames];
    rt::frame_placements(q.data(), X);
    for (int f = 0; f < rt::n_frames; ++f) {
      const Eigen::Isometry3d P = world->link_pose(rt::frame_names[size_t(f)]);
      const Eigen::Map<const Eigen::Vector3d> p(X + 12 * f);
      const Eigen::Map<const Eigen::Matrix3d> R(X + 12 * f + 3);
      worst = std::max({worst, (P.translation() - p).norm(), (P.linear() - R).norm()});
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(World, HalfSittingStandsOnTheSoles) {
  Eigen::VectorXd q = inputs().half_sitting;
  EXPECT_NEAR(sim::talos::sole_height(q), 0.0, 2e-3);  // the SRDF's base height puts the soles on z = 0
}

}  // namespace
