// Device-side joint driver (see joint_driver.hpp). No heap, no exceptions, no OS calls.
#include "firmware_bridge/joint_driver.hpp"

namespace fb {
namespace {
float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
}  // namespace

void JointDriver::enter(DriverState s, uint64_t now_us, FaultCode why) {
  if (state_ == s) return;
  state_ = s;
  state_change_us_ = now_us;
  if (why != FaultCode::kNone) pending_fault_ = why;
}

void JointDriver::accept_setpoint(const uint8_t* slot, uint16_t seq, bool seq16, uint64_t now_us) {
  uint8_t seq4 = 0;
  bool clamped = false;
  const Setpoint sp = decode_setpoint_slot(cfg_.ranges, slot, &seq4, &clamped);
  const uint16_t s = seq16 ? seq : seq4;
  const uint16_t mask = seq16 ? 0xFFFF : 0xF;
  if (has_sp_ && uint16_t((seq_ + 1) & mask) != s) ++cnt_.seq_gaps;
  seq_ = s;
  sp_ = sp;
  has_sp_ = true;
  last_clamped_ = clamped;
  if (clamped) ++cnt_.clamped;
  ++cnt_.setpoints;
  last_host_us_ = now_us;
}

RxResult JointDriver::on_frame(const CanFrame& f, uint64_t now_us) {
  const uint32_t node = cfg_.node_id;
  const bool fd = (f.flags & kFlagFd) != 0;
  auto malformed = [&] {
    ++cnt_.malformed;
    if (pending_fault_ == FaultCode::kNone &&
        (!malformed_reported_ || now_us - malformed_reported_us_ >= kMalformedReportPeriodUs)) {
      pending_fault_ = FaultCode::kMalformedFrames;
      malformed_reported_ = true;
      malformed_reported_us_ = now_us;
    }
    return RxResult::kMalformed;
  };

  if (f.id == can_id::kEStop) {
    if (f.len < 2 || f.data[0] != kEStopMagic) return malformed();
    enter(DriverState::kEStop, now_us, FaultCode::kEStop);
    return RxResult::kEStop;
  }
  if (f.id == can_id::kHeartbeat) {
    if (f.len < 2) return malformed();
    last_host_us_ = now_us;
    ++cnt_.heartbeats;
    return RxResult::kHeartbeat;
  }
  if (f.id == can_id::kCommand || f.id == can_id::kCommand + node) {
    if (f.len < 1) return malformed();
    if (f.data[0] == uint8_t(Command::kEnable)) {
      host_timeout_ = false;
      last_host_us_ = now_us;
      enter(DriverState::kActive, now_us, FaultCode::kNone);
      has_sp_ = false;  // never resume an old setpoint: wait for a fresh one (damping until then)
    } else if (f.data[0] == uint8_t(Command::kDisable)) {
      enter(DriverState::kDisabled, now_us, FaultCode::kNone);
    } else {
      return malformed();
    }
    return RxResult::kCommand;
  }
  if (cfg_.mode == BusMode::kFd && f.id == can_id::kSetpointGroup + uint32_t(group_of(int(node)))) {
    const int slot = slot_of(int(node));
    if (!fd || f.len < kGroupHeaderLen || !fd_valid_len(f.len)) return malformed();
    if ((f.data[2] & (1u << slot)) == 0) return RxResult::kIgnored;  // frame carries other joints only
    if (f.len < kGroupHeaderLen + kSlotLen * (slot + 1) || (f.data[2] & 0x80)) return malformed();
    accept_setpoint(f.data + kGroupHeaderLen + kSlotLen * slot, group_seq(f), true, now_us);
    return RxResult::kSetpoint;
  }
  if (cfg_.mode == BusMode::kClassic && f.id == can_id::kSetpoint + node) {
    if (fd || f.len != kSlotLen) return malformed();
    accept_setpoint(f.data, 0, false, now_us);
    return RxResult::kSetpoint;
  }
  return RxResult::kIgnored;
}

float JointDriver::step(uint64_t now_us, float q, float v) {
  if (state_ == DriverState::kActive && now_us - last_host_us_ > cfg_.heartbeat_timeout_us &&
      now_us > last_host_us_) {
    host_timeout_ = true;
    enter(DriverState::kDamping, now_us, FaultCode::kHostTimeout);
  }
  const float tmax = cfg_.ranges.limits.tau_max;
  float tau = 0.f;
  switch (state_) {
    case DriverState::kActive:
      tau = has_sp_ ? sp_.tau_ff + sp_.kp * (sp_.q - q) + sp_.kd * (sp_.v - v) : -cfg_.damping_kd * v;
      break;
    case DriverState::kDamping:
    case DriverState::kEStop:
      tau = -cfg_.damping_kd * v;
      break;
    case DriverState::kDisabled:
      tau = 0.f;
      break;
  }
  if (!(tau == tau)) tau = 0.f;  // measured NaN: command nothing rather than NaN
  const float sat = clampf(tau, -tmax, tmax);
  saturated_ = sat != tau;
  tau_ = sat;
  return sat;
}

uint8_t JointDriver::status_bits() const {
  uint8_t s = 0;
  if (state_ == DriverState::kActive) s |= status::kEnabled;
  if (state_ == DriverState::kDamping || state_ == DriverState::kEStop ||
      (state_ == DriverState::kActive && !has_sp_))
    s |= status::kDamping;
  if (state_ == DriverState::kEStop) s |= status::kEStop;
  if (host_timeout_) s |= status::kHostTimeout;
  if (saturated_) s |= status::kTorqueSaturated;
  if (last_clamped_) s |= status::kSetpointClamped;
  if (pending_fault_ != FaultCode::kNone) s |= status::kFault;
  return s;
}

void JointDriver::make_feedback(CanFrame& out, float q, float v, float temperature) const {
  out = CanFrame{};
  out.id = can_id::kFeedback + cfg_.node_id;
  out.len = 8;
  out.flags = cfg_.mode == BusMode::kFd ? uint8_t(kFlagFd | kFlagBrs) : uint8_t(0);
  Feedback fbk;
  fbk.q = q;
  fbk.v = v;
  fbk.tau = tau_;
  fbk.temperature = temperature;
  fbk.status = status_bits();
  fbk.seq_echo = uint8_t(seq_);
  encode_feedback(cfg_.ranges, fbk, out.data);
}

bool JointDriver::pop_fault(CanFrame& out) {
  if (pending_fault_ == FaultCode::kNone) return false;
  make_fault(out, cfg_.mode, cfg_.node_id, pending_fault_, uint8_t(state_),
             uint16_t(cnt_.malformed > 0xFFFF ? 0xFFFF : cnt_.malformed), cnt_.malformed);
  pending_fault_ = FaultCode::kNone;
  return true;
}

}  // namespace fb
