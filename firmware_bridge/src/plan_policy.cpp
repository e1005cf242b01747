#include "firmware_bridge/plan_policy.hpp"

namespace fb {

bool PlanPolicy::sample(int64_t t_ns, std::span<const JointMeasurement> x, std::span<Setpoint> out,
                        int64_t& plan_stamp_ns) noexcept {
  box_.update();
  const JointPlan& p = box_.read();
  if (p.n_knots <= 0) return false;
  plan_stamp_ns = p.stamp_ns;
  const int n = int(out.size()) < p.n_joints ? int(out.size()) : p.n_joints;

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
    Setpoint& s = out[size_t(j)];
    s.q = lerp(p.q, j);
    s.v = lerp(p.v, j);
    const float kp = -Kq[size_t(j)][size_t(j)], kd = -Kv[size_t(j)][size_t(j)];
    s.kp = kp > 0.f ? kp : 0.f;
    s.kd = kd > 0.f ? kd : 0.f;
    float ff = lerp(p.tau, j);
    for (int i = 0; i < n; ++i) {
      if (i == j) continue;
      ff += Kq[size_t(j)][size_t(i)] * dq[i] + Kv[size_t(j)][size_t(i)] * dv[i];
    }
    // Diagonal terms of the wrong sign for a PD gain stay on the host.
    if (kp <= 0.f) ff += Kq[size_t(j)][size_t(j)] * dq[j];
    if (kd <= 0.f) ff += Kv[size_t(j)][size_t(j)] * dv[j];
    s.tau_ff = ff;
  }
  return true;
}

}  // namespace fb
