// Host-side bridge with simulated drivers in memory (no sockets): clamping, watchdog, e-stop,
// recovery, and the allocation-free cycle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "alloc_counter.hpp"
#include "firmware_bridge/bridge.hpp"
#include "firmware_bridge/loop.hpp"
#include "firmware_bridge/plan_policy.hpp"
#include "firmware_bridge/transport.hpp"
#include "sim_devices.hpp"
#include "talos_fixture.hpp"

using namespace fb;

namespace {
constexpr int64_t kMs = 1'000'000;

// A Bridge and the simulated drivers of every bus, stepped 1 ms at a time in memory.
struct Rig {
  const BridgeModel& m;
  std::vector<JointLimits> lims;
  std::unique_ptr<SyntheticTrajectory> traj;
  std::unique_ptr<Bridge> br;
  std::array<test::SimBus, kMaxBuses> buses;
  int64_t t = 0;

  // TALOS with the synthetic trajectory (overshoot > 1 asks for more than the limits).
  explicit Rig(float overshoot = 1.f) : m(test::talos_model()) {
    lims = m.joint_limits();
    SyntheticTrajectory::Options opt;
    opt.overshoot = overshoot;
    traj = std::make_unique<SyntheticTrajectory>(lims, opt);
    init(*traj);
  }
  Rig(const BridgeModel& model, PolicySource& policy) : m(model) { init(policy); }
  void init(PolicySource& policy) {
    br = std::make_unique<Bridge>(m, policy);
    for (int b = 0; b < m.n_buses; ++b) buses[size_t(b)].init(m, b);
  }
  // One 1 ms cycle: bridge -> devices -> bridge.
  void step(bool host_alive = true) {
    t += kMs;
    if (host_alive) br->cycle(t);
    Outbox& ob = br->outbox();
    for (int b = 0; b < m.n_buses; ++b) {
      for (int k = 0; k < ob.count[size_t(b)]; ++k)
        buses[size_t(b)].on_host_frame(ob.frames[size_t(b)][size_t(k)], uint64_t(t / 1000) + 100, 1e-3f,
                                       [&](const CanFrame& f) { br->on_frame(b, f, t + 200'000); });
      buses[size_t(b)].tick(uint64_t(t / 1000) + 300, [&](const CanFrame& f) { br->on_frame(b, f, t + 300'000); });
    }
    ob.clear();
  }
  test::SimBus::Node& node(const char* joint) {
    const int j = test::talos_config().joint_index(joint);
    return buses[size_t(m.joints[size_t(j)].bus)].nodes[size_t(m.joints[size_t(j)].node_id)];
  }
  bool pop_event(uint32_t c, Event* out = nullptr) {
    Event e;
    while (br->events().pop(e))
      if (e.cause == c) {
        if (out) *out = e;
        return true;
      }
    return false;
  }
};
}  // namespace

TEST(Bridge, EnableRefusedUntilFeedbackThenDevicesFollowSetpoints) {
  Rig r;
  EXPECT_FALSE(r.br->request_enable(r.t));  // no plan, no feedback yet
  EXPECT_TRUE(r.pop_event(cause::kEnableRefused));
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  for (int i = 0; i < 50; ++i) r.step();
  EXPECT_EQ(r.br->state(), BridgeState::kActive);
  for (int j = 0; j < r.m.n_joints; ++j) {
    const JointModel& jm = r.m.joints[size_t(j)];
    const test::SimBus::Node& nd = r.buses[size_t(jm.bus)].nodes[size_t(jm.node_id)];
    EXPECT_EQ(nd.drv.state(), DriverState::kActive) << j;
    const Setpoint& sent = r.br->sent(j);
    EXPECT_NEAR(nd.drv.setpoint().q, sent.q, 0.5 * jm.ranges.q.step() + 1e-5);
    EXPECT_NEAR(nd.drv.setpoint().tau_ff, sent.tau_ff, 0.5 * jm.ranges.tau.step() + 1e-4);
    EXPECT_EQ(r.br->joint_stats(j).late, 0u);
    EXPECT_EQ(nd.drv.counters().seq_gaps, 0u);
  }
}

TEST(Bridge, NeverSendsOutsideTheLimits) {
  Rig r(3.0f);  // the policy asks for three times the range
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  uint32_t clamped = 0;
  for (int i = 0; i < 2000; ++i) {
    r.step();
    for (int j = 0; j < r.m.n_joints; ++j) {
      const JointLimits& l = r.m.joints[size_t(j)].ranges.limits;
      const Setpoint& s = r.br->sent(j);
      ASSERT_GE(s.q, l.q_lower); ASSERT_LE(s.q, l.q_upper);
      ASSERT_LE(std::fabs(s.v), l.v_max); ASSERT_LE(std::fabs(s.tau_ff), l.tau_max);
    }
  }
  for (int j = 0; j < r.m.n_joints; ++j) clamped += r.br->joint_stats(j).clamped;
  EXPECT_GT(clamped, 1000u);
}

TEST(Bridge, StalePlanGoesSafeAndNeedsExplicitReenable) {
  Rig r;
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  r.step();
  r.traj->freeze_plan(true);
  const int64_t frozen_at = r.t;
  int64_t tripped = 0;
  for (int i = 0; i < 100 && !tripped; ++i) {
    r.step();
    if (r.br->state() == BridgeState::kSafe) tripped = r.t;
  }
  Event e;
  ASSERT_TRUE(r.pop_event(cause::kPlanStale, &e));
  EXPECT_EQ(e.to, BridgeState::kSafe);
  // The plan stamp is the last 10 ms boundary before freezing; the watchdog trips 50 ms after it.
  const int64_t stamp = frozen_at - frozen_at % (10 * kMs);
  EXPECT_EQ(tripped, stamp + 51 * kMs);
  // Safe mode: damping setpoints (kp 0, kd = damping_kd) to every joint.
  r.step();
  for (int j = 0; j < r.m.n_joints; ++j) {
    EXPECT_EQ(r.br->sent(j).kp, 0.f);
    EXPECT_EQ(r.br->sent(j).kd, 2.f);
  }
  EXPECT_FALSE(r.br->request_enable(r.t));  // still stale
  r.traj->freeze_plan(false);
  r.step();
  r.step();
  EXPECT_EQ(r.br->state(), BridgeState::kSafe);  // fresh plan alone does not resume
  EXPECT_TRUE(r.br->request_enable(r.t));
  r.step();
  EXPECT_EQ(r.br->state(), BridgeState::kActive);
}

TEST(Bridge, SilentJointDetectedAndReported) {
  Rig r;
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  for (int i = 0; i < 10; ++i) r.step();
  r.node("arm_right_5_joint").mute = true;
  const int64_t muted = r.t;
  while (r.br->state() == BridgeState::kActive && r.t < muted + 100 * kMs) r.step();
  Event e;
  ASSERT_TRUE(r.pop_event(cause::kFeedbackLost, &e));
  EXPECT_EQ(e.joint, test::talos_config().joint_index("arm_right_5_joint"));
  EXPECT_EQ(e.bus, 2);
  // Last feedback at muted + 0.2 ms; timeout 5 ms; checked each 1 ms cycle.
  EXPECT_GT(e.t_ns - muted, 5 * kMs);
  EXPECT_LE(e.t_ns - muted, 7 * kMs);
  EXPECT_GT(r.br->joint_stats(e.joint).late, 0u);
  EXPECT_FALSE(r.br->request_enable(r.t));
  r.node("arm_right_5_joint").mute = false;
  r.step();
  EXPECT_TRUE(r.pop_event(cause::kFeedbackResumed));
  EXPECT_TRUE(r.br->request_enable(r.t));
}

TEST(Bridge, BusOffAndErrorPassiveTripTheWatchdog) {
  for (BusError err : {BusError::kBusOff, BusError::kErrorPassive}) {
    Rig r;
    for (int i = 0; i < 3; ++i) r.step();
    ASSERT_TRUE(r.br->request_enable(r.t));
    r.step();
    r.br->on_bus_error(3, err, r.t);
    EXPECT_EQ(r.br->state(), BridgeState::kSafe);
    EXPECT_TRUE(r.pop_event(err == BusError::kBusOff ? cause::kBusOff : cause::kErrorPassive));
    EXPECT_FALSE(r.br->request_enable(r.t));
    r.br->on_bus_error(3, BusError::kRestarted, r.t);
    r.step();
    EXPECT_TRUE(r.br->request_enable(r.t));
  }
}

TEST(Bridge, EStopReachesEveryDriverAndLatches) {
  Rig r;
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  for (int i = 0; i < 5; ++i) r.step();
  r.br->request_estop(r.t);
  EXPECT_EQ(r.br->state(), BridgeState::kEStop);
  for (int b = 0; b < r.m.n_buses; ++b) EXPECT_EQ(r.br->outbox().frames[size_t(b)][0].id, can_id::kEStop);
  r.t -= kMs;  // deliver the immediate e-stop frames within this cycle
  r.step(false);
  for (int j = 0; j < r.m.n_joints; ++j) {
    const JointModel& jm = r.m.joints[size_t(j)];
    EXPECT_EQ(r.buses[size_t(jm.bus)].nodes[size_t(jm.node_id)].drv.state(), DriverState::kEStop) << j;
  }
  for (int i = 0; i < 10; ++i) r.step();
  EXPECT_EQ(r.br->state(), BridgeState::kEStop);
  EXPECT_TRUE(r.br->request_enable(r.t));
  r.step();
  for (int j = 0; j < r.m.n_joints; ++j) {
    const JointModel& jm = r.m.joints[size_t(j)];
    EXPECT_EQ(r.buses[size_t(jm.bus)].nodes[size_t(jm.node_id)].drv.state(), DriverState::kActive) << j;
  }
}

TEST(Bridge, DeviceWatchdogDampsWhenHostStops) {
  Rig r;
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  for (int i = 0; i < 30; ++i) r.step();
  const int64_t last = r.t;
  for (int i = 0; i < 40; ++i) r.step(false);
  for (int j = 0; j < r.m.n_joints; ++j) {
    const JointModel& jm = r.m.joints[size_t(j)];
    const JointDriver& d = r.buses[size_t(jm.bus)].nodes[size_t(jm.node_id)].drv;
    ASSERT_EQ(d.state(), DriverState::kDamping) << j;
    const int64_t after_us = int64_t(d.state_change_us()) - int64_t(d.last_host_rx_us());
    EXPECT_GT(after_us, 20000);
    EXPECT_LE(after_us, 21000);  // timeout + one device tick
    EXPECT_GT(int64_t(d.state_change_us()) * 1000, last);
  }
}

TEST(Bridge, CycleIsAllocationFree) {
  Rig r;
  MemoryTransport tr(r.m.n_buses, 4096);
  HostLoop loop(*r.br, tr, 16);
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  // Warm-up, then count over 20000 cycles including RX of feedback, fault handling, logging.
  auto run_cycles = [&](int n) {
    for (int i = 0; i < n; ++i) {
      r.t += kMs;
      for (int b = 0; b < r.m.n_buses; ++b) {
        Outbox& ob = r.br->outbox();
        for (int k = 0; k < ob.count[size_t(b)]; ++k)
          r.buses[size_t(b)].on_host_frame(ob.frames[size_t(b)][size_t(k)], uint64_t(r.t / 1000), 1e-3f,
                                           [&](const CanFrame& f) { tr.inject(b, f, r.t); });
      }
      loop.iterate(r.t);
      Event e;
      while (r.br->events().pop(e)) {
      }
      if (i == n / 2) r.br->request_estop(r.t);
      if (i == n / 2 + 10) r.br->request_enable(r.t);
    }
  };
  run_cycles(1000);
  test_support::arm_alloc_counter(true);
  const uint64_t before = test_support::alloc_count();
  run_cycles(20000);
  const uint64_t allocs = test_support::alloc_count() - before;
  test_support::arm_alloc_counter(false);
  EXPECT_EQ(allocs, 0u);
  EXPECT_GT(tr.sent(0), 20000u);
  // The counter is live (the test is not vacuous).
  test_support::arm_alloc_counter(true);
  const uint64_t b2 = test_support::alloc_count();
  { auto* p = new std::vector<int>(100); delete p; }
  EXPECT_GE(test_support::alloc_count() - b2, 2u);
  test_support::arm_alloc_counter(false);
}

TEST(Bridge, EStopFrameSentExactlyRepeatsTimesOncePerCycle) {
  Rig r;
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  r.step();
  r.br->request_estop(r.t);
  int total = 0;
  for (int c = 0; c < 6; ++c) {
    if (c > 0) {
      r.t += kMs;
      r.br->cycle(r.t);
    }
    int per_bus0 = 0;
    for (int b = 0; b < r.m.n_buses; ++b)
      for (int k = 0; k < r.br->outbox().count[size_t(b)]; ++k)
        if (r.br->outbox().frames[size_t(b)][size_t(k)].id == can_id::kEStop) {
          ++total;
          if (b == 0) ++per_bus0;
        }
    EXPECT_LE(per_bus0, 1) << "cycle " << c;
    r.br->outbox().clear();
  }
  EXPECT_EQ(total, r.m.estop_repeats * r.m.n_buses);
}

TEST(Bridge, HoldModeKeepsTheLastMeasuredPositionWithLowGains) {
  BridgeModel m = test::talos_model();
  m.safe_mode = SafeMode::kHold;
  std::vector<JointLimits> lims = m.joint_limits();
  SyntheticTrajectory traj(lims, {});
  Rig r(m, traj);
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  for (int i = 0; i < 300; ++i) r.step();  // joints move along the trajectory
  std::vector<float> q_at_trip;
  for (int j = 0; j < m.n_joints; ++j) q_at_trip.push_back(r.br->measurement(j).q);
  r.br->on_bus_error(0, BusError::kBusOff, r.t);
  ASSERT_EQ(r.br->state(), BridgeState::kSafe);
  for (int i = 0; i < 20; ++i) r.step();
  for (int j = 0; j < m.n_joints; ++j) {
    const Setpoint& s = r.br->sent(j);
    const JointLimits& l = m.joints[size_t(j)].ranges.limits;
    EXPECT_FLOAT_EQ(s.q, std::clamp(q_at_trip[size_t(j)], l.q_lower, l.q_upper)) << j;
    EXPECT_FLOAT_EQ(s.kp, std::min(m.hold_kp, l.kp_max)) << j;
    EXPECT_FLOAT_EQ(s.kd, std::min(m.hold_kd, l.kd_max)) << j;
    EXPECT_EQ(s.v, 0.f);
    EXPECT_EQ(s.tau_ff, 0.f);
  }
}

TEST(Bridge, PlanPolicyStopsBeingPublishedAndTheWatchdogTrips) {
  const BridgeModel& m = test::talos_model();
  const std::vector<JointLimits> limits = m.joint_limits();
  PlanPolicy pol(limits);
  Rig r(m, pol);
  const int64_t& t = r.t;
  Bridge& br = *r.br;
  auto publish = [&] {
    JointPlan& p = pol.writer();
    p.stamp_ns = t;
    p.n_joints = m.n_joints;
    p.n_knots = 2;
    p.t_ns[0] = t;
    p.t_ns[1] = t + 100 * kMs;
    for (int j = 0; j < m.n_joints; ++j) {
      const JointLimits& l = m.joints[size_t(j)].ranges.limits;
      p.q[0][size_t(j)] = p.q[1][size_t(j)] = 0.5f * (l.q_lower + l.q_upper);
      p.Kq[0][size_t(j)][size_t(j)] = -50.f;
      p.Kv[0][size_t(j)][size_t(j)] = -2.f;
    }
    pol.publish();
  };
  auto step = [&] { r.step(); };
  step();
  EXPECT_FALSE(br.request_enable(t));  // no plan yet
  publish();
  for (int i = 0; i < 3; ++i) step();
  ASSERT_TRUE(br.request_enable(t));
  for (int i = 0; i < 100; ++i) {
    if (i % 10 == 0) publish();  // 100 Hz replans
    step();
  }
  EXPECT_EQ(br.state(), BridgeState::kActive);
  EXPECT_FLOAT_EQ(br.sent(0).kp, 50.f);
  const int64_t last_plan = t - 10 * kMs;  // stamp of the publish before the last 10 steps
  while (br.state() == BridgeState::kActive && t < last_plan + 200 * kMs) step();
  EXPECT_EQ(br.state(), BridgeState::kSafe);
  EXPECT_EQ(t, last_plan + m.plan_max_age_ns + kMs);
}

TEST(Bridge, ClassicCanBusOneFramePerJointWithFourBitSequence) {
  const BridgeConfig cfg = load_config(std::string(FB_CONFIG_DIR) + "/test_classic_kvaser.yaml", TALOS_URDF);
  const BridgeModel m = BridgeModel::from_config(cfg);
  ASSERT_EQ(m.n_joints, 2);
  std::vector<JointLimits> lims = m.joint_limits();
  SyntheticTrajectory traj(lims, {});
  Rig r(m, traj);
  for (int i = 0; i < 3; ++i) r.step();
  ASSERT_TRUE(r.br->request_enable(r.t));
  for (int i = 0; i < 40; ++i) {
    r.t += kMs;
    r.br->cycle(r.t);
    int setpoints = 0;
    for (int k = 0; k < r.br->outbox().count[0]; ++k) {
      const CanFrame& f = r.br->outbox().frames[0][size_t(k)];
      EXPECT_EQ(f.flags, 0);  // classic frames only
      EXPECT_LE(f.len, 8);
      setpoints += f.id > can_id::kSetpoint && f.id <= can_id::kSetpoint + 2;
    }
    EXPECT_EQ(setpoints, 2);
    r.t -= kMs;
    r.step(false);  // deliver this cycle's frames
  }
  for (int j = 0; j < m.n_joints; ++j) {
    const JointModel& jm = m.joints[size_t(j)];
    const JointDriver& d = r.buses[0].nodes[size_t(jm.node_id)].drv;
    EXPECT_EQ(d.state(), DriverState::kActive);
    EXPECT_EQ(d.counters().seq_gaps, 0u);  // 4-bit sequence wraps 2.5 times without a gap
    EXPECT_EQ(d.last_seq(), r.br->seq() & 0xF);
    EXPECT_NEAR(d.setpoint().q, r.br->sent(j).q, 0.5 * jm.ranges.q.step() + 1e-5);
    EXPECT_EQ(r.br->joint_stats(j).late, 0u);
  }
}
