// Device side of the joint bus protocol: the logic a joint's motor driver runs.
//
// Plain C++ core: no heap, no exceptions, no OS calls, no globals; time is passed in (microseconds
// of any monotonic clock). The simulator runs one JointDriver per joint; an MCU would run the same
// code from its CAN interrupt (on_frame) and its current-loop timer (step).
//
//   tau = tau_ff + kp (q* - q) + kd (v* - v), saturated at +-tau_max      (state kActive)
//   tau = -kd_damp v, saturated                                           (kDamping, kEStop)
//   tau = 0                                                               (kDisabled)
//
// kActive drops to kDamping when neither a heartbeat nor a setpoint arrived for
// heartbeat_timeout_us (latched: only an explicit Enable command returns to kActive). An
// emergency-stop frame latches kEStop until Enable. Every latch queues one fault report; malformed
// frames queue a kMalformedFrames report too, at most one per kMalformedReportPeriodUs.
#pragma once
#include <cstdint>

#include "firmware_bridge/can_frame.hpp"
#include "firmware_bridge/protocol.hpp"

namespace fb {

inline constexpr uint64_t kMalformedReportPeriodUs = 100000;

struct JointDriverConfig {
  JointRanges ranges;
  BusMode mode = BusMode::kFd;
  uint8_t node_id = 1;                     // 1..63
  uint32_t heartbeat_timeout_us = 20000;   // host silence that triggers damping
  float damping_kd = 1.f;                  // N m s / rad in kDamping / kEStop
};

enum class DriverState : uint8_t { kDisabled = 0, kActive = 1, kDamping = 2, kEStop = 3 };

// What on_frame did with a frame.
enum class RxResult : uint8_t {
  kIgnored,    // not addressed to this node
  kSetpoint,   // a new setpoint was accepted
  kHeartbeat,
  kCommand,
  kEStop,
  kMalformed,  // addressed to this node (or broadcast) but invalid: counted
};

struct JointDriverCounters {
  uint32_t setpoints = 0;
  uint32_t seq_gaps = 0;       // setpoints whose sequence number was not previous + 1
  uint32_t malformed = 0;
  uint32_t clamped = 0;        // setpoints whose decoded value lay outside the limits
  uint32_t heartbeats = 0;
};

class JointDriver {
 public:
  JointDriver() = default;
  explicit JointDriver(const JointDriverConfig& cfg) : cfg_(cfg) {}

  RxResult on_frame(const CanFrame& f, uint64_t now_us);
  // Control law; call at the driver's control rate. Returns the commanded torque.
  float step(uint64_t now_us, float q, float v);
  // Feedback frame for the last step (q, v measured; tau from step).
  void make_feedback(CanFrame& out, float q, float v, float temperature) const;
  // Pops one pending fault report; false if none.
  bool pop_fault(CanFrame& out);

  DriverState state() const { return state_; }
  const Setpoint& setpoint() const { return sp_; }
  bool has_setpoint() const { return has_sp_; }
  uint16_t last_seq() const { return seq_; }
  uint64_t last_host_rx_us() const { return last_host_us_; }
  uint64_t state_change_us() const { return state_change_us_; }
  const JointDriverCounters& counters() const { return cnt_; }
  const JointDriverConfig& config() const { return cfg_; }
  float last_tau() const { return tau_; }
  uint8_t status_bits() const;

 private:
  void accept_setpoint(const uint8_t* slot, uint16_t seq, bool seq16, uint64_t now_us);
  void enter(DriverState s, uint64_t now_us, FaultCode why);

  JointDriverConfig cfg_{};
  DriverState state_ = DriverState::kDisabled;
  Setpoint sp_{};
  bool has_sp_ = false;
  bool saturated_ = false;
  bool last_clamped_ = false;
  bool host_timeout_ = false;
  uint16_t seq_ = 0;
  uint64_t last_host_us_ = 0;
  uint64_t state_change_us_ = 0;
  float tau_ = 0.f;
  JointDriverCounters cnt_{};
  FaultCode pending_fault_ = FaultCode::kNone;
  uint64_t malformed_reported_us_ = 0;
  bool malformed_reported_ = false;
};

}  // namespace fb
