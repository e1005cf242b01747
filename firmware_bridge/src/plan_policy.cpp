#include "firmware_bridge/plan_policy.hpp"

namespace fb {

PlanPolicy::PlanPolicy(std::span<const JointLimits> limits) noexcept
    : n_limits_(limits.size() < size_t(kMaxJoints) ? int(limits.size()) : kMaxJoints) {
  for (int j = 0; j < n_limits_; ++j) limits_[size_t(j)] = limits[size_t(j)];
}

bool PlanPolicy::sample(int64_t t_ns, std::span<const JointMeasurement> x, std::span<Setpoint> out,
                        int64_t& plan_stamp_ns) noexcept {
  box_.update();
  const JointPlan& p = box_.read();
  if (p.n_knots <= 0) return false;
  plan_stamp_ns = p.stamp_ns;
  int n = int(out.size()) < p.n_joints ? int(out.size()) : p.n_joints;
  if (n > n_limits_) n = n_limits_;

  // Knot k with t_k <= t < t_k+1 (clamped to the plan), interpolation weight a in [0, 1].
  int k = 0;
  while (k + 1 < p.n_knots && p.t_ns[size_t(k + 1)] <= t_ns) ++k;
  float a = 0.f;
  if (k + 1 < p.n_knots && t_ns > p.t_ns[size_t(k)])
    a = float(double(t_ns - p.t_ns[size_t(k)]) / double(p.t_ns[size_t(k + 1)] - p.t_ns[size_t(k)]));
  const int k1 = k + 1 < p.n_knots ? k + 1 : k;
  auto lerp = [&](const std::array<std::array<float, kMaxJoints>, kMaxKnots>& f, int j) {
    return f[size_t(k)][size_t(j)] + a * (f[size_t(k1)][size_t(j)] - f[size_t(k)][size_t(j)]);
  };

  // Deviations from the plan (zero for a joint without feedback yet).
  float dq[kMaxJoints], dv[kMaxJoints];
  for (int i = 0; i < n; ++i) {
    const bool ok = size_t(i) < x.size() && x[size_t(i)].valid;
    dq[i] = ok ? x[size_t(i)].q - lerp(p.q, i) : 0.f;
    dv[i] = ok ? x[size_t(i)].v - lerp(p.v, i) : 0.f;
  }
  const auto& Kq = p.Kq[size_t(k)];
  const auto& Kv = p.Kv[size_t(k)];
  for (int j = 0; j < n; ++j) {
    float u = lerp(p.tau, j);
    for (int i = 0; i < n; ++i) u += Kq[size_t(j)][size_t(i)] * dq[i] + Kv[size_t(j)][size_t(i)] * dv[i];
    const float q_ref = lerp(p.q, j), v_ref = lerp(p.v, j);
    out[size_t(j)] = split_feedback(limits_[size_t(j)], u, q_ref, v_ref, -Kq[size_t(j)][size_t(j)],
                                    -Kv[size_t(j)][size_t(j)], q_ref + dq[j], v_ref + dv[j]);
  }
  return true;
}

}  // namespace fb
