#include "firmware_bridge/bridge_model.hpp"

#include <fmt/format.h>

namespace fb {

JointDriverConfig BridgeModel::driver_config(int j) const {
  const JointModel& jm = joints[size_t(j)];
  JointDriverConfig c;
  c.ranges = jm.ranges;
  c.mode = buses[size_t(jm.bus)].mode;
  c.node_id = uint8_t(jm.node_id);
  c.heartbeat_timeout_us = device_timeout_us;
  c.damping_kd = damping_kd;
  return c;
}

std::vector<JointLimits> BridgeModel::joint_limits() const {
  std::vector<JointLimits> limits;
  for (int j = 0; j < n_joints; ++j) limits.push_back(joints[size_t(j)].ranges.limits);
  return limits;
}

BridgeModel BridgeModel::from_config(const BridgeConfig& cfg) {
  BridgeModel m;
  if (cfg.joints.size() > size_t(kMaxJoints))
    throw ConfigError(fmt::format("{}: {} joints, at most {} supported", cfg.source, cfg.joints.size(), kMaxJoints));
  if (cfg.buses.size() > size_t(kMaxBuses))
    throw ConfigError(fmt::format("{}: {} buses, at most {} supported", cfg.source, cfg.buses.size(), kMaxBuses));
  m.n_joints = int(cfg.joints.size());
  m.n_buses = int(cfg.buses.size());
  for (int b = 0; b < m.n_buses; ++b) {
    BusModel& bm = m.buses[size_t(b)];
    bm.mode = cfg.buses[size_t(b)].mode;
    bm.joint_of_node.fill(-1);
  }
  for (int j = 0; j < m.n_joints; ++j) {
    const JointConfig& jc = cfg.joints[size_t(j)];
    if (!(jc.limits.q_upper > jc.limits.q_lower) || !(jc.limits.tau_max > 0))
      throw ConfigError(fmt::format("{}: joint '{}' has no limits (apply the URDF limits first)", cfg.source, jc.name));
    JointModel& jm = m.joints[size_t(j)];
    jm.ranges = make_ranges(jc.limits, float(cfg.position_margin), float(cfg.over_range));
    jm.bus = jc.bus;
    jm.node_id = jc.node_id;
    BusModel& bm = m.buses[size_t(jc.bus)];
    bm.joint_of_node[size_t(jc.node_id)] = int16_t(j);
    ++bm.n_joints;
  }
  for (int b = 0; b < m.n_buses; ++b) {
    BusModel& bm = m.buses[size_t(b)];
    for (int g = 0; g < kMaxGroups; ++g) {
      bool used = false;
      for (int s = 0; s < kSlotsPerGroup; ++s) {
        const int node = g * kSlotsPerGroup + s + 1;
        if (node <= kMaxNodeId && bm.joint_of_node[size_t(node)] >= 0) used = true;
      }
      if (used) bm.groups[size_t(bm.n_groups++)] = int8_t(g);
    }
  }
  m.period_ns = int64_t(1e9 / cfg.rate_hz + 0.5);
  m.heartbeat_period_ns = int64_t(1e9 / cfg.heartbeat_hz + 0.5);
  m.plan_max_age_ns = int64_t(cfg.plan_max_age_s * 1e9 + 0.5);
  m.feedback_timeout_ns = int64_t(cfg.feedback_timeout_s * 1e9 + 0.5);
  m.estop_repeats = cfg.estop_repeats;
  m.safe_mode = cfg.safe_mode;
  m.damping_kd = float(cfg.damping_kd);
  m.hold_kp = float(cfg.hold_kp);
  m.hold_kd = float(cfg.hold_kd);
  m.device_timeout_us = uint32_t(cfg.device_timeout_s * 1e6 + 0.5);
  return m;
}

}  // namespace fb
