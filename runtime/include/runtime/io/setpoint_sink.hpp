// Where the 1 kHz loop sends per-joint setpoints: the simulated joint drivers today, the CAN
// bridge later. One fb::Setpoint per actuated joint (kernel joint order):
//     q*, v*, tau_ff, kp, kd   ->   the driver applies tau = tau_ff + kp (q* - q) + kd (v* - v)
// saturated at its effort limit (fb::JointDriver, the single implementation of that law).
#pragma once
#include <span>

#include "firmware_bridge/protocol.hpp"

namespace runtime::io {

class SetpointSink {
 public:
  virtual ~SetpointSink() = default;
  // t: s, time the setpoints were computed for. Must not block or allocate.
  virtual void send(double t, std::span<const fb::Setpoint> setpoints) noexcept = 0;
};

}  // namespace runtime::io
