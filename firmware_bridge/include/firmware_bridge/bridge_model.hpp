// Immutable description of the host side, built once from a BridgeConfig with limits applied:
// fixed-size per-joint and per-bus tables the 1 kHz loop reads (no strings, no containers).
#pragma once

#include <vector>
#include <array>
#include <cstdint>

#include "firmware_bridge/bus_config.hpp"
#include "firmware_bridge/joint_driver.hpp"
#include "firmware_bridge/policy.hpp"

namespace fb {

inline constexpr int kMaxBuses = 8;

struct JointModel {
  JointRanges ranges;
  int bus = 0;
  int node_id = 0;
};

struct BusModel {
  BusMode mode = BusMode::kFd;
  int n_joints = 0;
  std::array<int16_t, kMaxNodeId + 1> joint_of_node{};  // -1 = no joint at that node ID
  std::array<int8_t, kMaxGroups> groups{};              // FD: group numbers in use
  int n_groups = 0;
};

struct BridgeModel {
  int n_joints = 0;
  int n_buses = 0;
  std::array<JointModel, kMaxJoints> joints{};  // (n_joints) config order
  std::array<BusModel, kMaxBuses> buses{};      // (n_buses)
  int64_t period_ns = 1'000'000;
  int64_t heartbeat_period_ns = 10'000'000;
  int64_t plan_max_age_ns = 50'000'000;
  int64_t feedback_timeout_ns = 5'000'000;
  int estop_repeats = 3;
  SafeMode safe_mode = SafeMode::kDamping;
  float damping_kd = 2.f, hold_kp = 20.f, hold_kd = 2.f;
  uint32_t device_timeout_us = 20000;

  // The device-side configuration of joint j, consistent with this host model (the simulator and
  // the tests build their JointDrivers from it).
  JointDriverConfig driver_config(int joint) const;

  // Throws ConfigError if the config exceeds the fixed sizes or has no limits applied.
  static BridgeModel from_config(const BridgeConfig& cfg);
  // Every joint's limits in config order (allocates: for set-up, not the 1 kHz loop).
  std::vector<JointLimits> joint_limits() const;
};

}  // namespace fb
