// The 1 kHz side of the policy hand-off: evaluates u = u*_k + K_k (x (-) x*(t)) (see
// runtime/io/policy.hpp) on the measured state and turns it into joint-driver setpoints the way
// firmware_bridge's PlanPolicy does: the joint-diagonal gains go to the drivers as kp, kd (they
// close them at their own rate on fresh measurements) and everything else (u*, the base and
// cross-joint feedback) goes into tau_ff, so tau_ff + kp (q* - q) + kd (v* - v) = u at the
// sampling instant, after the drivers clamp the setpoint to the joint's limits (fb::split_feedback:
// a gain above the joint's ceiling keeps its excess in tau_ff). A diagonal gain of the wrong sign
// for a PD stays in tau_ff with kp = 0. Allocation-free after construction.
#pragma once
#include <Eigen/Core>
#include <span>
#include <vector>

#include "firmware_bridge/protocol.hpp"
#include "runtime/io/policy.hpp"

namespace sim::talos {

class PolicyFollower {
 public:
  // limits: every joint's (kernel order), as the drivers clamp setpoints to them.
  explicit PolicyFollower(std::vector<fb::JointLimits> limits);
  // Fills one setpoint per joint (kernel order) at time t from the measured q (nq), v (nv).
  // Returns false (setpoints untouched) if the policy has no knots.
  bool evaluate(const runtime::io::Policy& p, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                std::span<fb::Setpoint> out) noexcept;
  // The last evaluation's nominal state and full torque u (for logging).
  const Eigen::VectorXd& q_ref() const { return q_ref_; }
  const Eigen::VectorXd& u() const { return u_; }

 private:
  std::vector<fb::JointLimits> limits_;
  Eigen::VectorXd q_ref_, v_ref_, dq_, dx_, u_, tmp_q_;
};

}  // namespace sim::talos
