// PlanPolicy: the split of u = u* + K (x - x*) into driver PD gains + host feed-forward is exact
// after the driver clamps the setpoint to the joint's limits,
// the plan hand-off never tears, and sampling does not allocate.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "firmware_bridge/plan_policy.hpp"

using namespace fb;

namespace {
void fill_plan(JointPlan& p, int n, int64_t stamp, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  p.stamp_ns = stamp;
  p.n_joints = n;
  p.n_knots = 4;
  for (int k = 0; k < p.n_knots; ++k) {
    p.t_ns[size_t(k)] = stamp + k * 10'000'000;
    for (int j = 0; j < n; ++j) {
      p.q[size_t(k)][size_t(j)] = u(rng);
      p.v[size_t(k)][size_t(j)] = u(rng);
      p.tau[size_t(k)][size_t(j)] = 10 * u(rng);
      for (int i = 0; i < n; ++i) {
        p.Kq[size_t(k)][size_t(j)][size_t(i)] = (i == j ? -100.f : 5.f) * std::fabs(u(rng)) * (i == j || u(rng) > 0 ? 1 : -1);
        p.Kv[size_t(k)][size_t(j)][size_t(i)] = (i == j ? -5.f : 0.5f) * std::fabs(u(rng));
      }
    }
  }
  p.Kq[0][3][3] = 7.f;  // a diagonal entry of the wrong sign for a PD gain
  for (int k = 0; k < p.n_knots; ++k)
    for (int j : {5, 8}) {  // gains above joint 5's ceiling (test_limits)
      p.Kq[size_t(k)][size_t(j)][size_t(j)] = -100.f;
      p.Kv[size_t(k)][size_t(j)][size_t(j)] = -5.f;
    }
}

// Wide limits but for three joints: a low gain ceiling (5), a position range the plan leaves
// (6), a torque range its feed-forward would leave (7).
std::vector<JointLimits> test_limits(int n) {
  std::vector<JointLimits> l(size_t(n), JointLimits{-10.f, 10.f, 50.f, 1000.f, 1000.f, 100.f});
  l[5].kp_max = 20.f;
  l[5].kd_max = 1.f;
  l[6].q_lower = 0.9f;
  l[6].q_upper = 1.0f;
  l[7].tau_max = 0.5f;
  return l;
}
}  // namespace

TEST(PlanPolicy, DriverPdPlusFeedForwardEqualsTheAffineLaw) {
  constexpr int n = 32;
  std::mt19937 rng(7);
  const std::vector<JointLimits> lim = test_limits(n);
  PlanPolicy pol(lim);
  fill_plan(pol.writer(), n, 1'000'000'000, rng);
  const JointPlan ref = pol.writer();
  pol.publish();
  std::array<JointMeasurement, n> x;
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (auto& m : x) m = {u(rng), u(rng), 0.f, true};
  std::array<Setpoint, n> out;
  int64_t stamp = 0;
  for (int64_t t : {int64_t(1'000'000'000), int64_t(1'004'000'000), int64_t(1'017'500'000)}) {
    ASSERT_TRUE(pol.sample(t, x, out, stamp));
    EXPECT_EQ(stamp, 1'000'000'000);
    const int k = int((t - ref.t_ns[0]) / 10'000'000);
    const float a = float(t - ref.t_ns[size_t(k)]) / 1e7f;
    auto L = [&](const auto& f, int i) { return f[size_t(k)][size_t(i)] + a * (f[size_t(k + 1)][size_t(i)] - f[size_t(k)][size_t(i)]); };
    for (int j = 0; j < n; ++j) {
      double uj = L(ref.tau, j);
      for (int i = 0; i < n; ++i)
        uj += double(ref.Kq[size_t(k)][size_t(j)][size_t(i)]) * (x[size_t(i)].q - L(ref.q, i)) +
              double(ref.Kv[size_t(k)][size_t(j)][size_t(i)]) * (x[size_t(i)].v - L(ref.v, i));
      Setpoint s = out[size_t(j)];
      if (j == 7) {  // u beyond the torque limit: the driver saturates it, no PD share
        EXPECT_NEAR(s.tau_ff, uj, 1e-3 * (1 + std::fabs(uj)));
        continue;
      }
      // What the driver applies: the setpoint is already within the joint's limits.
      EXPECT_FALSE(clamp_to_limits(lim[size_t(j)], s)) << "joint " << j;
      const double driver = s.tau_ff + s.kp * (s.q - x[size_t(j)].q) + s.kd * (s.v - x[size_t(j)].v);
      EXPECT_NEAR(driver, uj, 1e-3 * (1 + std::fabs(uj))) << "joint " << j << " t " << t;
      if (j != 6) {
        EXPECT_NEAR(s.q, L(ref.q, j), 1e-6);
      }
    }
    if (k == 0) {
      EXPECT_EQ(out[3].kp, 0.f);  // the wrong-sign diagonal of knot 0 stayed on the host
    }
    EXPECT_EQ(out[5].kp, 20.f);  // at the ceiling, the excess in tau_ff
    EXPECT_EQ(out[5].kd, 1.f);
    EXPECT_GT(out[8].kp, 20.f);  // the same gains elsewhere go through
    EXPECT_FLOAT_EQ(out[6].q, std::clamp(L(ref.q, 6), 0.9f, 1.0f));
    EXPECT_EQ(out[7].kp, 0.f);   // a tau_ff out of range: u alone
    EXPECT_EQ(out[7].kd, 0.f);
  }
}

TEST(PlanPolicy, NoPlanMeansNoSample) {
  PlanPolicy pol(test_limits(8));
  std::array<Setpoint, 4> out;
  int64_t stamp = -1;
  EXPECT_FALSE(pol.sample(0, {}, out, stamp));
}

TEST(PlanPolicy, HandOffNeverTearsAndNeverAllocates) {
  const std::vector<JointLimits> lim(8, JointLimits{-1e5f, 1e5f, 50.f, 1000.f, 1000.f, 100.f});  // q* up to 1e5
  PlanPolicy pol(lim);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (int64_t s = 1; !stop; ++s) {
      JointPlan& p = pol.writer();
      p.stamp_ns = s;
      p.n_joints = 8;
      p.n_knots = 2;
      p.t_ns[0] = 0;
      p.t_ns[1] = 1'000'000'000;
      for (int j = 0; j < 8; ++j) p.q[0][size_t(j)] = p.q[1][size_t(j)] = float(s % 100000);
      pol.publish();
    }
  });
  std::array<Setpoint, 8> out;
  int64_t stamp = 0, last = 0;
  size_t torn = 0, changes = 0;
  while (!pol.sample(0, {}, out, stamp)) {
  }
  test_support::arm_alloc_counter(true);
  const uint64_t a0 = test_support::alloc_count();
  const auto t_end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  uint64_t samples = 0;
  while ((changes < 200 || samples < 100000) && std::chrono::steady_clock::now() < t_end) {
    ++samples;
    pol.sample(500'000'000, {}, out, stamp);
    for (int j = 0; j < 8; ++j)
      if (out[size_t(j)].q != float(stamp % 100000)) ++torn;
    if (stamp < last) ++torn;  // never an older plan after a newer one
    changes += stamp != last;
    last = stamp;
  }
  const uint64_t allocs = test_support::alloc_count() - a0;
  test_support::arm_alloc_counter(false);
  stop = true;
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(allocs, 0u);
  EXPECT_GT(changes, 10u);  // the reader really saw new plans (not vacuous)
}
