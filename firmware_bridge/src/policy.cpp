#include "firmware_bridge/policy.hpp"

#include <cmath>

namespace fb {

SyntheticTrajectory::SyntheticTrajectory(std::span<const JointLimits> limits, Options opt) : opt_(opt) {
  n_ = int(limits.size() < size_t(kMaxJoints) ? limits.size() : size_t(kMaxJoints));
  for (int j = 0; j < n_; ++j) lim_[j] = limits[size_t(j)];
}

Setpoint SyntheticTrajectory::target(int j, int64_t t_ns) const noexcept {
  const JointLimits& l = lim_[j];
  const double t = double(t_ns) * 1e-9;
  const double w = 2.0 * M_PI * opt_.base_frequency_hz * (1.0 + 0.05 * j);
  const double phi = 0.7 * j;
  const double c = 0.5 * (l.q_lower + l.q_upper);
  const double a = opt_.overshoot * opt_.amplitude * 0.5 * (l.q_upper - l.q_lower);
  const double s = std::sin(w * t + phi), co = std::cos(w * t + phi);
  Setpoint sp;
  sp.q = float(c + a * s);
  sp.v = float(opt_.overshoot * std::fmin(a * w, 0.8 * l.v_max) * co);
  sp.tau_ff = float(opt_.overshoot * 0.2 * l.tau_max * s);
  sp.kp = opt_.kp_fraction * l.kp_max;
  sp.kd = opt_.kd_fraction * l.kd_max;
  return sp;
}

bool SyntheticTrajectory::sample(int64_t t_ns, std::span<const JointMeasurement>, std::span<Setpoint> out,
                                 int64_t& plan_stamp_ns) noexcept {
  if (!frozen_) stamp_ = t_ns - t_ns % opt_.replan_period_ns;
  plan_stamp_ns = stamp_;
  const int n = int(out.size()) < n_ ? int(out.size()) : n_;
  for (int j = 0; j < n; ++j) out[size_t(j)] = target(j, t_ns);
  return true;
}

}  // namespace fb
