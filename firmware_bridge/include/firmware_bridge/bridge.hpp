// Host side of the bridge: the per-cycle logic between the policy and the buses.
//
// Model/workspace split: a Bridge holds every mutable value (joint states, counters, outbox,
// watchdog) for one immutable BridgeModel, sized at construction; none of its methods allocate.
// Threading: one real-time thread calls on_frame/on_bus_error/cycle and drains the outbox;
// request_* may come from that thread too (the runner forwards operator requests through atomics).
//
// Watchdog: while kActive, any of plan stale (or missing), a joint's feedback older than the
// feedback timeout, bus-off or error-passive, a non-finite policy output, repeated send errors, or a
// driver reporting host timeout / e-stop moves the bridge to kSafe (damping, or hold the last
// measured position with low gains, as configured). request_estop() moves it to kEStop and sends an
// e-stop frame on every bus. Leaving kSafe or kEStop needs request_enable(), which is refused while
// a cause persists. Every transition, and every refused enable, is pushed to the event log.
#pragma once
#include <array>
#include <cstdint>

#include "firmware_bridge/bridge_model.hpp"
#include "firmware_bridge/event_log.hpp"

namespace fb {

enum class BusError : uint8_t { kNone, kErrorWarning, kErrorPassive, kBusOff, kRestarted };

inline constexpr int kMaxOutFrames = kMaxNodeId + 4;  // per bus per cycle: classic setpoints + cmd + e-stop + heartbeat

struct Outbox {
  std::array<std::array<CanFrame, kMaxOutFrames>, kMaxBuses> frames{};
  std::array<int, kMaxBuses> count{};
  void clear() noexcept { count.fill(0); }
};

struct JointStats {
  uint32_t feedback = 0;      // feedback frames decoded
  uint32_t late = 0;          // cycles that started without this cycle-1's feedback
  uint32_t lost_events = 0;   // times the feedback timeout expired
  uint32_t clamped = 0;       // setpoints clamped to the limits before sending
  uint32_t faults = 0;        // fault reports received
};

struct BusStats {
  uint32_t rx = 0, tx = 0, tx_errors = 0, malformed = 0, unknown = 0, error_frames = 0;
};

class Bridge {
 public:
  Bridge(const BridgeModel& model, PolicySource& policy);

  // RX path: one decoded CAN frame from bus `bus`, kernel time stamp t_ns.
  void on_frame(int bus, const CanFrame& f, int64_t t_ns) noexcept;
  void on_bus_error(int bus, BusError e, int64_t t_ns) noexcept;
  // Result of sending one frame (0 or -errno), so persistent TX failure trips the watchdog.
  void on_send_result(int bus, int rc) noexcept;

  // One control cycle at now_ns: watchdog, policy, clamp, encode setpoints (+ heartbeat when due)
  // into the outbox. The caller sends the outbox and clears it.
  void cycle(int64_t now_ns) noexcept;

  void request_estop(int64_t now_ns) noexcept;  // also queues the e-stop frames at once
  bool request_enable(int64_t now_ns) noexcept;  // false (and logged) while a cause persists
  void request_disable(int64_t now_ns) noexcept;

  Outbox& outbox() noexcept { return out_; }
  BridgeState state() const noexcept { return state_; }
  uint32_t active_causes() const noexcept { return causes_; }
  EventLog& events() noexcept { return log_; }
  const BridgeModel& model() const noexcept { return m_; }
  const JointMeasurement& measurement(int j) const noexcept { return meas_[size_t(j)]; }
  const Feedback& feedback(int j) const noexcept { return fb_[size_t(j)]; }
  const Setpoint& sent(int j) const noexcept { return sent_[size_t(j)]; }
  const JointStats& joint_stats(int j) const noexcept { return jstats_[size_t(j)]; }
  const BusStats& bus_stats(int b) const noexcept { return bstats_[size_t(b)]; }
  uint16_t seq() const noexcept { return seq_; }  // sequence number of the last cycle sent
  uint64_t cycles() const noexcept { return cycles_; }

 private:
  void transition(BridgeState to, int64_t t, uint32_t why, int joint, int bus, uint32_t detail) noexcept;
  void raise(uint32_t why, int64_t t, int joint, int bus, uint32_t detail) noexcept;
  uint32_t current_causes(int64_t now_ns, int* joint) noexcept;
  void fill_safe(int j, Setpoint& sp) const noexcept;
  CanFrame* push(int bus) noexcept;
  // cycle()'s steps, in order; send_frames sends a bus's setpoints with one of the last two.
  void watch_feedback(int64_t now_ns, uint16_t prev_seq) noexcept;
  void sample_policy(int64_t now_ns) noexcept;
  void choose_setpoints() noexcept;
  void send_frames(int64_t now_ns) noexcept;
  void send_group_setpoints(int bus, int64_t now_ns) noexcept;
  void send_classic_setpoints(int bus) noexcept;
  void log(const Event& e) noexcept { log_.push(e); }

  const BridgeModel& m_;
  PolicySource& policy_;
  BridgeState state_ = BridgeState::kDisabled;
  uint32_t causes_ = 0;  // latched causes since the last enable
  std::array<JointMeasurement, kMaxJoints> meas_{};
  std::array<Feedback, kMaxJoints> fb_{};
  std::array<int64_t, kMaxJoints> fb_t_{};
  std::array<bool, kMaxJoints> lost_{};
  std::array<float, kMaxJoints> hold_q_{};
  std::array<Setpoint, kMaxJoints> target_{};
  std::array<Setpoint, kMaxJoints> sent_{};
  std::array<JointStats, kMaxJoints> jstats_{};
  std::array<BusStats, kMaxBuses> bstats_{};
  std::array<BusError, kMaxBuses> bus_err_{};
  std::array<int, kMaxBuses> tx_fail_streak_{};
  Outbox out_{};
  EventLog log_{};
  uint16_t seq_ = 0;
  uint64_t cycles_ = 0;
  int64_t last_hb_ns_ = INT64_MIN / 2;
  uint8_t hb_counter_ = 0;
  int estop_left_ = 0;
  bool estop_sent_now_ = false;  // request_estop() queued this cycle's e-stop frames already
  int64_t now_ns_ = 0;           // time of the last cycle (or request)
  bool have_plan_ = false;
  bool policy_invalid_ = false;
  int64_t plan_stamp_ns_ = 0;
  uint32_t pending_cmd_ = 0;  // Command to broadcast on every bus at the next cycle (0 = none)
};

}  // namespace fb
