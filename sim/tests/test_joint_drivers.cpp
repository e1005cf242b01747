// The simulated drivers are firmware_bridge's JointDriver fed through the real protocol: the
// applied torque is the PD law on the decoded (quantised) setpoint, saturated at the URDF
// effort limit, and a silent host makes the drivers damp.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "firmware_bridge/bus_config.hpp"
#include "sim/joint_drivers.hpp"

namespace {

std::vector<std::string> config_order(const fb::BridgeConfig& c) {
  std::vector<std::string> n;
  for (const auto& j : c.joints) n.push_back(j.name);
  return n;
}

TEST(JointDrivers, ApplyThePdLawOnQuantisedSetpointsAndSaturate) {
  const fb::BridgeConfig cfg = fb::load_config(SIM_BUS_CONFIG, SIM_TALOS_URDF);
  std::vector<std::string> names = config_order(cfg);
  std::reverse(names.begin(), names.end());  // a state order different from the config's
  sim::JointDriverBank bank(cfg, names);
  const int n = bank.size();
  ASSERT_EQ(n, 32);
  bank.enable(0);
  std::vector<fb::Setpoint> sp(static_cast<size_t>(n));
  Eigen::VectorXd q(n), v(n), tau(n);
  for (int j = 0; j < n; ++j) {
    const fb::JointLimits& l = bank.limits(j);
    const float mid = 0.5f * (l.q_lower + l.q_upper);
    sp[size_t(j)] = {mid, 0.1f * l.v_max, 0.1f * l.tau_max, 0.2f * l.kp_max, 0.1f * l.kd_max};
    q[j] = mid - 0.01;
    v[j] = 0.0;
  }
  bank.send(0.001, sp);
  bank.step(1000, q, v, tau);
  for (int j = 0; j < n; ++j) {
    const fb::JointLimits& l = bank.limits(j);
    const fb::Setpoint& s = sp[size_t(j)];
    const double expect = s.tau_ff + s.kp * (s.q - q[j]) + s.kd * (s.v - v[j]);
    // Quantisation: 16-bit q, 12-bit v and tau, 10-bit gains over their ranges.
    const double tol = 0.01 * l.tau_max + s.kp * 1e-4 * (l.q_upper - l.q_lower + 0.2) + 1e-3 * l.kd_max * l.v_max;
    EXPECT_NEAR(tau[j], std::clamp(expect, -double(l.tau_max), double(l.tau_max)), tol) << names[size_t(j)];
    EXPECT_EQ(bank.driver(j).counters().setpoints, 1u);
  }
  // Far from the setpoint every joint saturates at exactly its effort limit.
  for (int j = 0; j < n; ++j) q[j] = bank.limits(j).q_upper + 20.0;  // kp * 20 rad > 2 tau_max for every joint
  bank.send(0.002, sp);
  bank.step(2000, q, v, tau);
  for (int j = 0; j < n; ++j) EXPECT_FLOAT_EQ(float(tau[j]), -bank.limits(j).tau_max) << names[size_t(j)];
}

TEST(JointDrivers, DampWhenTheHostFallsSilent) {
  const fb::BridgeConfig cfg = fb::load_config(SIM_BUS_CONFIG, SIM_TALOS_URDF);
  const std::vector<std::string> names = config_order(cfg);
  sim::JointDriverBank bank(cfg, names);
  bank.enable(0);
  std::vector<fb::Setpoint> sp(static_cast<size_t>(bank.size()));
  bank.send(0.0, sp);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(bank.size()), v = Eigen::VectorXd::Constant(bank.size(), 0.5), tau(bank.size());
  bank.step(1000, q, v, tau);
  EXPECT_EQ(bank.driver(0).state(), fb::DriverState::kActive);
  bank.step(100000, q, v, tau);  // 100 ms without frames > the 20 ms device timeout
  EXPECT_EQ(bank.driver(0).state(), fb::DriverState::kDamping);
  EXPECT_LT(tau[0], 0.0);  // -kd_damp v
}

}  // namespace
