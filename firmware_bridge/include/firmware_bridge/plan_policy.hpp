// The runtime's plan as a PolicySource: x* = (q*, v*), u* = tau* at knots t_k, and the Riccati
// feedback gain K_k = [K_q K_v] (n x 2n, joint block) held over [t_k, t_k+1).
//
// At time t the full affine law is u = u*(t) + K_q (q - q*(t)) + K_v (v - v*(t)), with q*, v*, u*
// interpolated linearly between knots and K from the knot at or before t. The bridge splits it
// (split_feedback): kp_j = -K_q[j][j], kd_j = -K_v[j][j] go to the driver, which closes them at
// its own rate on fresh q, v, as far as the joint's limits let them through; tau_ff_j is the rest
// of u_j, so that the driver's output tau_ff + kp (q* - q) + kd (v* - v) equals u exactly (up to
// quantisation). A diagonal entry of the wrong sign for a PD gain (positive -K would be kp < 0)
// stays in tau_ff with kp = 0, and so does the excess of a gain above the joint's ceiling. Beyond
// the last knot the last knot is held (and the plan-age watchdog will trip).
//
// Hand-off: the replanning thread fills writer() and calls publish(); the 1 kHz loop picks the
// newest plan at its next sample() (TripleBuffer: no locks, no copies, no allocation).
#pragma once
#include <array>
#include <cstdint>
#include <span>

#include "firmware_bridge/policy.hpp"
#include "firmware_bridge/triple_buffer.hpp"

namespace fb {

inline constexpr int kMaxKnots = 32;

struct JointPlan {
  int64_t stamp_ns = 0;  // when the plan was computed (plan-age watchdog)
  int n_knots = 0;
  int n_joints = 0;
  std::array<int64_t, kMaxKnots> t_ns{};
  std::array<std::array<float, kMaxJoints>, kMaxKnots> q{}, v{}, tau{};       // (n_knots x n_joints)
  std::array<std::array<std::array<float, kMaxJoints>, kMaxJoints>, kMaxKnots> Kq{}, Kv{};  // (n_knots x n x n)
};

class PlanPolicy final : public PolicySource {
 public:
  // limits: per joint of the plans, in their order (the bridge's BridgeModel::joints); a plan's
  // joints beyond them get no setpoint.
  explicit PlanPolicy(std::span<const JointLimits> limits) noexcept;
  JointPlan& writer() noexcept { return box_.writer(); }
  void publish() noexcept { box_.publish(); }
  bool sample(int64_t t_ns, std::span<const JointMeasurement> x, std::span<Setpoint> out,
              int64_t& plan_stamp_ns) noexcept override;

 private:
  TripleBuffer<JointPlan> box_;
  std::array<JointLimits, kMaxJoints> limits_{};
  int n_limits_ = 0;
};

}  // namespace fb
