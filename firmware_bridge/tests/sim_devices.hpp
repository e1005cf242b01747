// Test-side device simulation: the JointDrivers of one bus with a unit-inertia plant per joint,
// answering every setpoint with a feedback frame as the real drivers do.
#pragma once
#include <array>
#include <atomic>

#include "firmware_bridge/bridge_model.hpp"
#include "firmware_bridge/joint_driver.hpp"

namespace fb::test {

struct SimBus {
  struct Node {
    JointDriver drv;
    int joint = -1;
    float q = 0, v = 0;
    std::atomic<bool> mute{false};  // stops answering (a joint that dies)
  };
  std::array<Node, kMaxNodeId + 1> nodes{};  // by node ID
  int n = 0;
  std::array<int, kMaxNodeId> ids{};

  void init(const BridgeModel& m, int bus) {
    for (int j = 0; j < m.n_joints; ++j) {
      const JointModel& jm = m.joints[size_t(j)];
      if (jm.bus != bus) continue;
      Node& nd = nodes[size_t(jm.node_id)];
      nd.drv = JointDriver(m.driver_config(j));
      nd.joint = j;
      nd.q = 0.5f * (jm.ranges.limits.q_lower + jm.ranges.limits.q_upper);
      ids[size_t(n++)] = jm.node_id;
    }
  }
  // Feeds a host frame to every node. For each node that accepted a setpoint, steps its plant by
  // dt and writes a feedback frame through emit(frame). Fault reports are emitted too.
  template <class Emit>
  void on_host_frame(const CanFrame& f, uint64_t now_us, float dt, Emit&& emit) {
    on_host_frame(f, now_us, dt, emit, [](const Node&) {});
  }
  // Same, calling on_setpoint(node) for every node that accepted a setpoint from f.
  template <class Emit, class OnSetpoint>
  void on_host_frame(const CanFrame& f, uint64_t now_us, float dt, Emit&& emit, OnSetpoint&& on_setpoint) {
    for (int k = 0; k < n; ++k) {
      Node& nd = nodes[size_t(ids[size_t(k)])];
      const RxResult r = nd.drv.on_frame(f, now_us);
      if (nd.mute) continue;
      CanFrame out;
      if (nd.drv.pop_fault(out)) emit(out);
      if (r != RxResult::kSetpoint) continue;
      on_setpoint(nd);
      const float tau = nd.drv.step(now_us, nd.q, nd.v);
      nd.v += dt * (tau - 0.5f * nd.v);
      nd.q += dt * nd.v;
      nd.drv.make_feedback(out, nd.q, nd.v, 35.f);
      emit(out);
    }
  }
  // Steps every node without a frame (device-side watchdog runs even when the host is silent).
  template <class Emit>
  void tick(uint64_t now_us, Emit&& emit) {
    for (int k = 0; k < n; ++k) {
      Node& nd = nodes[size_t(ids[size_t(k)])];
      nd.drv.step(now_us, nd.q, nd.v);
      CanFrame out;
      if (!nd.mute && nd.drv.pop_fault(out)) emit(out);
    }
  }
};

}  // namespace fb::test
