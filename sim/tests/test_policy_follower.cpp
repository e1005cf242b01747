// The policy follower and the emulated drivers together apply the policy's torque
// u = u* + K (x (-) x*) even where the Riccati gains' joint diagonal exceeds the drivers' gain
// ceilings (the MPC's hip and torso gains reach 2.4x the 1000 N m/rad ceiling in the paper
// scenario): the excess stays in tau_ff instead of being clamped away by the driver.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "firmware_bridge/bus_config.hpp"
#include "runtime/io/policy.hpp"
#include "sim/joint_drivers.hpp"
#include "sim/policy_follower.hpp"
#include "sim_test_support.hpp"

namespace {

using namespace sim_test;
namespace rt = robots::talos;

TEST(PolicyFollower, DriversApplyThePolicysTorqueWhenItsGainsExceedTheirCeilings) {
  const auto& in = inputs();
  sim::JointDriverBank drivers(fb::load_config(SIM_BUS_CONFIG, in.paths.urdf), sim::talos::joint_names());
  sim::talos::PolicyFollower follower(drivers.joint_limits());
  drivers.enable(0);

  // One knot pair at half_sitting with small torques; K's joint diagonal at 3x each joint's gain
  // ceilings, plus cross-joint terms.
  runtime::io::Policy p(rt::nq, rt::nv, rt::nj, 2);
  p.n_knots = 2;
  p.t << 0.0, 0.01;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> r(-1.0, 1.0);
  for (int k = 0; k < 2; ++k) {
    p.q.col(k) = in.half_sitting;
    Eigen::MatrixXd& K = p.K[size_t(k)];
    for (int j = 0; j < rt::nj; ++j) {
      const fb::JointLimits& l = drivers.limits(j);
      p.u(j, k) = 0.05 * l.tau_max * r(rng);
      K(j, 6 + j) = -3.0 * l.kp_max;
      K(j, rt::nv + 6 + j) = -3.0 * l.kd_max;
      K(j, 6 + (j + 1) % rt::nj) = 20.0 * r(rng);
    }
  }
  // Measured: every joint 2 mrad and 0.01 rad/s off the plan (the base on it).
  Eigen::VectorXd q = in.half_sitting, v = Eigen::VectorXd::Zero(rt::nv);
  for (int j = 0; j < rt::nj; ++j) {
    q[7 + j] += 0.002 * r(rng);
    v[6 + j] = 0.01 * r(rng);
  }
  std::vector<fb::Setpoint> sp(static_cast<size_t>(rt::nj));
  ASSERT_TRUE(follower.evaluate(p, 0.0, q, v, sp));
  drivers.send(0.0, sp);
  Eigen::VectorXd tau(rt::nj);
  drivers.step(0, q.tail(rt::nj), v.tail(rt::nj), tau);

  double worst = 0.0, excess = 0.0;
  for (int j = 0; j < rt::nj; ++j) {
    const fb::JointLimits& l = drivers.limits(j);
    const double u = std::clamp(follower.u()[j], -double(l.tau_max), double(l.tau_max));
    // Quantisation of the setpoint fields (16-bit q, 12-bit v and tau, 10-bit gains).
    const double tol = 2e-3 * l.tau_max + l.kp_max * 2e-4 + l.kd_max * 1e-3;
    EXPECT_NEAR(tau[j], u, tol) << rt::joint_names[j];
    EXPECT_LE(sp[size_t(j)].kp, l.kp_max);
    worst = std::max(worst, std::abs(tau[j] - u));
    // What a driver clamping kp to its ceiling would have dropped.
    excess = std::max(excess, 2.0 * l.kp_max * std::abs(q[7 + j] - in.half_sitting[7 + j]));
  }
  std::printf("[ figures ] applied vs policy torque: max error %.3f N m; the clamped gains' excess was up to %.1f N m\n",
              worst, excess);
  EXPECT_GT(excess, 1.0);  // the case is not vacuous
}

}  // namespace
