// Host-side policy input of the 1 kHz loop.
//
// The runtime publishes a plan (x*, u*, K over the horizon) at replan rate; between replans the
// bridge samples it every cycle through this interface. The bridge sends the drivers
//   q*, v*       : the planned joint trajectory at t,
//   tau_ff       : u*(t) + K_{u,x}(x - x*) evaluated on the host with the full state (base included),
//   kp, kd       : the joint-diagonal gains the drivers close at their own, faster rate.
// See docs/firmware_bridge.md ("Policy evaluation") for why. Implementations must be noexcept and
// allocation-free in sample().
#pragma once
#include <cstdint>
#include <span>

#include "firmware_bridge/protocol.hpp"

namespace fb {

inline constexpr int kMaxJoints = 64;

// Latest measured state of one joint as the bridge decoded it.
struct JointMeasurement {
  float q = 0.f, v = 0.f, tau = 0.f;
  bool valid = false;  // at least one feedback frame received
};

class PolicySource {
 public:
  virtual ~PolicySource() = default;
  // Fills out[j] for time t_ns (host CLOCK_MONOTONIC). Returns false if there is no plan yet.
  // plan_stamp_ns receives the time the plan in use was computed (for the plan-age watchdog).
  virtual bool sample(int64_t t_ns, std::span<const JointMeasurement> x, std::span<Setpoint> out,
                      int64_t& plan_stamp_ns) noexcept = 0;
};

// Synthetic setpoint trajectory for tests and benchmarks: every joint follows
//   q*(t) = c + a sin(w t + phi),  v* = a w cos(w t + phi),  tau_ff = 0.2 tau_max sin(w t + phi)
// inside its limits (c mid-range, a = amplitude * half span), with fixed gains. Its "plan" is
// re-stamped every replan_period_ns unless freeze_plan() was called (the plan then ages).
class SyntheticTrajectory final : public PolicySource {
 public:
  struct Options {
    float amplitude = 0.5f;       // fraction of the half range of each joint
    float base_frequency_hz = 0.5f;
    float kp_fraction = 0.3f;     // kp = kp_fraction * kp_max
    float kd_fraction = 0.1f;
    int64_t replan_period_ns = 10'000'000;
    float overshoot = 1.0f;       // > 1 drives q*, v*, tau outside the limits (tests clamping)
  };
  SyntheticTrajectory(std::span<const JointLimits> limits, Options opt);
  bool sample(int64_t t_ns, std::span<const JointMeasurement> x, std::span<Setpoint> out,
              int64_t& plan_stamp_ns) noexcept override;
  void freeze_plan(bool frozen) noexcept { frozen_ = frozen; }
  // The unclamped target of joint j at t (what sample() writes).
  Setpoint target(int j, int64_t t_ns) const noexcept;

 private:
  JointLimits lim_[kMaxJoints];
  int n_ = 0;
  Options opt_;
  bool frozen_ = false;
  int64_t stamp_ = 0;
};

}  // namespace fb
