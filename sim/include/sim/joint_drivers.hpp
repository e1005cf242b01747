// The simulated joints' motor drivers: one fb::JointDriver per joint (firmware_bridge's device
// side, the single implementation of tau = tau_ff + kp (q* - q) + kd (v* - v) saturated at the
// effort limit), configured from the same bus config and URDF limits as the real bridge.
//
// Setpoints reach the drivers as the bridge's CAN frames: send() encodes them with fb's protocol
// (FD group frames or classic per-node frames, per the bus config) and hands each frame to every
// driver on that bus through on_frame(), so fixed-point quantisation, clamping to limits,
// sequence checks and the drivers' host-timeout watchdog behave as on the robot. There is no bus
// timing model (a frame arrives in the cycle it is sent).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "firmware_bridge/bridge_model.hpp"
#include "firmware_bridge/can_frame.hpp"
#include "firmware_bridge/joint_driver.hpp"
#include "runtime/io/setpoint_sink.hpp"

namespace sim {

class JointDriverBank final : public runtime::io::SetpointSink {
 public:
  // joint_names: the state's joint order; every one must be in the bus config.
  JointDriverBank(const fb::BridgeConfig& config, const std::vector<std::string>& joint_names);

  int size() const { return int(drivers_.size()); }
  // Enable command to every driver (they hold damping until the first setpoint arrives).
  void enable(uint64_t now_us);
  // SetpointSink: setpoints in the state's joint order, t in seconds of sim time.
  void send(double t, std::span<const fb::Setpoint> setpoints) noexcept override;
  // One control step of every driver on the measured joint positions and velocities (nj);
  // writes the commanded, saturated torques (nj).
  void step(uint64_t now_us, const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
            Eigen::Ref<Eigen::VectorXd> tau) noexcept;
  const fb::JointDriver& driver(int j) const { return drivers_[size_t(j)]; }
  const fb::JointLimits& limits(int j) const { return drivers_[size_t(j)].config().ranges.limits; }
  std::vector<fb::JointLimits> joint_limits() const;  // every joint's, in the state's order

 private:
  void deliver(int bus, const fb::CanFrame& f, uint64_t now_us) noexcept;

  fb::BridgeModel model_;
  std::vector<fb::JointDriver> drivers_;       // state order
  std::vector<int> config_index_;              // state joint -> bridge joint
  std::vector<std::vector<int>> bus_joints_;   // bus -> state joints on it
  uint16_t seq_ = 0;
  fb::CanFrame frame_{};
};

}  // namespace sim
