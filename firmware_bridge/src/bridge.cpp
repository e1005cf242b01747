// Host-side cycle logic (see bridge.hpp). Nothing here allocates, throws or calls the OS.
#include "firmware_bridge/bridge.hpp"

#include <cmath>

namespace fb {
namespace {
bool finite_sp(const Setpoint& s) {
  return std::isfinite(s.q) && std::isfinite(s.v) && std::isfinite(s.tau_ff) && std::isfinite(s.kp) &&
         std::isfinite(s.kd);
}
}  // namespace

Bridge::Bridge(const BridgeModel& model, PolicySource& policy) : m_(model), policy_(policy) {
  for (int j = 0; j < m_.n_joints; ++j) {
    const JointLimits& l = m_.joints[size_t(j)].ranges.limits;
    hold_q_[size_t(j)] = 0.5f * (l.q_lower + l.q_upper);
  }
}

void Bridge::transition(BridgeState to, int64_t t, uint32_t why, int joint, int bus, uint32_t detail) noexcept {
  if (to == state_) return;
  if (to == BridgeState::kSafe || to == BridgeState::kEStop)
    for (int j = 0; j < m_.n_joints; ++j)
      if (meas_[size_t(j)].valid) hold_q_[size_t(j)] = meas_[size_t(j)].q;
  log(Event{t, state_, to, why, int16_t(joint), int16_t(bus), detail});
  state_ = to;
}

void Bridge::raise(uint32_t why, int64_t t, int joint, int bus, uint32_t detail) noexcept {
  causes_ |= why;
  if (state_ == BridgeState::kActive) transition(BridgeState::kSafe, t, why, joint, bus, detail);
}

CanFrame* Bridge::push(int bus) noexcept {
  int& n = out_.count[size_t(bus)];
  if (n >= kMaxOutFrames) return nullptr;
  return &out_.frames[size_t(bus)][size_t(n++)];
}

void Bridge::on_frame(int bus, const CanFrame& f, int64_t t_ns) noexcept {
  BusStats& bs = bstats_[size_t(bus)];
  const BusModel& bm = m_.buses[size_t(bus)];
  ++bs.rx;
  if (f.id > can_id::kFeedback && f.id <= can_id::kFeedback + kMaxNodeId) {
    const int j = bm.joint_of_node[f.id - can_id::kFeedback];
    if (j < 0) { ++bs.unknown; return; }
    if (f.len != 8) { ++bs.malformed; return; }
    const Feedback d = decode_feedback(m_.joints[size_t(j)].ranges, f.data);
    fb_[size_t(j)] = d;
    meas_[size_t(j)] = JointMeasurement{d.q, d.v, d.tau, true};
    fb_t_[size_t(j)] = t_ns;
    ++jstats_[size_t(j)].feedback;
    if (lost_[size_t(j)]) {
      lost_[size_t(j)] = false;
      log(Event{t_ns, state_, state_, cause::kFeedbackResumed, int16_t(j), int16_t(bus), 0});
    }
    return;
  }
  if (f.id > can_id::kFault && f.id <= can_id::kFault + kMaxNodeId) {
    const int j = bm.joint_of_node[f.id - can_id::kFault];
    FaultReport r;
    if (j < 0) { ++bs.unknown; return; }
    if (!parse_fault(f, r)) { ++bs.malformed; return; }
    ++jstats_[size_t(j)].faults;
    if (r.code == FaultCode::kHostTimeout || r.code == FaultCode::kEStop) {
      if (state_ == BridgeState::kActive) {
        raise(cause::kDeviceFault, t_ns, j, bus, uint32_t(r.code));
        return;
      }
    }
    log(Event{t_ns, state_, state_, cause::kDeviceFault, int16_t(j), int16_t(bus), uint32_t(r.code)});
    return;
  }
  ++bs.unknown;
}

void Bridge::on_bus_error(int bus, BusError e, int64_t t_ns) noexcept {
  ++bstats_[size_t(bus)].error_frames;
  bus_err_[size_t(bus)] = (e == BusError::kBusOff || e == BusError::kErrorPassive) ? e : BusError::kNone;
  if (e == BusError::kBusOff) raise(cause::kBusOff, t_ns, -1, bus, 0);
  if (e == BusError::kErrorPassive) raise(cause::kErrorPassive, t_ns, -1, bus, 0);
}

void Bridge::on_send_result(int bus, int rc) noexcept {
  BusStats& bs = bstats_[size_t(bus)];
  if (rc >= 0) {
    ++bs.tx;
    tx_fail_streak_[size_t(bus)] = 0;
    return;
  }
  ++bs.tx_errors;
  if (++tx_fail_streak_[size_t(bus)] == 3) raise(cause::kTxError, now_ns_, -1, bus, uint32_t(-rc));
}

void Bridge::fill_safe(int j, Setpoint& sp) const noexcept {
  const JointMeasurement& x = meas_[size_t(j)];
  const JointLimits& l = m_.joints[size_t(j)].ranges.limits;
  sp = Setpoint{};
  sp.q = x.valid ? x.q : 0.5f * (l.q_lower + l.q_upper);
  if (state_ == BridgeState::kDisabled) return;  // zero gains: drivers are disabled anyway
  if (m_.safe_mode == SafeMode::kHold && state_ == BridgeState::kSafe) {
    sp.q = hold_q_[size_t(j)];
    sp.kp = m_.hold_kp;
    sp.kd = m_.hold_kd;
  } else {
    sp.kd = m_.damping_kd;
  }
}

uint32_t Bridge::current_causes(int64_t now_ns, int* joint) noexcept {
  uint32_t c = 0;
  if (!have_plan_) c |= cause::kNoPlan;
  else if (now_ns - plan_stamp_ns_ > m_.plan_max_age_ns) c |= cause::kPlanStale;
  if (policy_invalid_) c |= cause::kPolicyInvalid;
  for (int j = 0; j < m_.n_joints; ++j)
    if (lost_[size_t(j)] || !meas_[size_t(j)].valid) {
      c |= cause::kFeedbackLost;
      if (joint) *joint = j;
    }
  for (int b = 0; b < m_.n_buses; ++b) {
    if (bus_err_[size_t(b)] == BusError::kBusOff) c |= cause::kBusOff;
    if (bus_err_[size_t(b)] == BusError::kErrorPassive) c |= cause::kErrorPassive;
    if (tx_fail_streak_[size_t(b)] >= 3) c |= cause::kTxError;
  }
  return c;
}

void Bridge::cycle(int64_t now_ns) noexcept {
  const uint16_t prev_seq = seq_;
  now_ns_ = now_ns;
  ++seq_;
  ++cycles_;
  watch_feedback(now_ns, prev_seq);
  sample_policy(now_ns);
  choose_setpoints();
  send_frames(now_ns);
}

// Feedback watchdog: late (previous cycle's answer missing) and lost (silent past the timeout).
void Bridge::watch_feedback(int64_t now_ns, uint16_t prev_seq) noexcept {
  for (int j = 0; j < m_.n_joints; ++j) {
    if (cycles_ == 1) fb_t_[size_t(j)] = now_ns;  // grace period starts with the first cycle
    const bool classic = m_.buses[size_t(m_.joints[size_t(j)].bus)].mode == BusMode::kClassic;
    const uint8_t want = classic ? uint8_t(prev_seq & 0xF) : uint8_t(prev_seq);
    if (cycles_ > 1 && fb_[size_t(j)].seq_echo != want) ++jstats_[size_t(j)].late;
    if (!lost_[size_t(j)] && now_ns - fb_t_[size_t(j)] > m_.feedback_timeout_ns) {
      lost_[size_t(j)] = true;
      ++jstats_[size_t(j)].lost_events;
      raise(cause::kFeedbackLost, now_ns, j, m_.joints[size_t(j)].bus, 0);
      if (state_ != BridgeState::kActive)
        log(Event{now_ns, state_, state_, cause::kFeedbackLost, int16_t(j), int16_t(m_.joints[size_t(j)].bus), 0});
    }
  }
}

// The policy's targets, the plan's age and the targets' validity.
void Bridge::sample_policy(int64_t now_ns) noexcept {
  int64_t stamp = plan_stamp_ns_;
  have_plan_ = policy_.sample(now_ns, std::span<const JointMeasurement>(meas_.data(), size_t(m_.n_joints)),
                              std::span<Setpoint>(target_.data(), size_t(m_.n_joints)), stamp);
  plan_stamp_ns_ = stamp;
  if (!have_plan_) raise(cause::kNoPlan, now_ns, -1, -1, 0);
  else if (now_ns - plan_stamp_ns_ > m_.plan_max_age_ns) raise(cause::kPlanStale, now_ns, -1, -1, 0);
  policy_invalid_ = false;
  if (have_plan_)
    for (int j = 0; j < m_.n_joints; ++j)
      if (!finite_sp(target_[size_t(j)])) {
        policy_invalid_ = true;
        raise(cause::kPolicyInvalid, now_ns, j, m_.joints[size_t(j)].bus, 0);
        break;
      }
}

// Setpoints: policy when active, safe values otherwise; always inside the limits.
void Bridge::choose_setpoints() noexcept {
  for (int j = 0; j < m_.n_joints; ++j) {
    Setpoint sp;
    if (state_ == BridgeState::kActive) sp = target_[size_t(j)];
    else fill_safe(j, sp);
    if (clamp_to_limits(m_.joints[size_t(j)].ranges.limits, sp) && state_ == BridgeState::kActive)
      ++jstats_[size_t(j)].clamped;
    sent_[size_t(j)] = sp;
  }
}

// Frames of every bus: command, e-stop repeats, setpoints, heartbeat.
void Bridge::send_frames(int64_t now_ns) noexcept {
  const bool hb_due = now_ns - last_hb_ns_ >= m_.heartbeat_period_ns;
  if (hb_due) last_hb_ns_ = (now_ns - last_hb_ns_ < 2 * m_.heartbeat_period_ns) ? last_hb_ns_ + m_.heartbeat_period_ns : now_ns;
  for (int b = 0; b < m_.n_buses; ++b) {
    const BusModel& bm = m_.buses[size_t(b)];
    if (pending_cmd_ != 0)
      if (CanFrame* f = push(b)) make_command(*f, bm.mode, 0, Command(pending_cmd_));
    if (estop_left_ > 0 && !estop_sent_now_)
      if (CanFrame* f = push(b)) make_estop(*f, bm.mode, 1);
    if (bm.mode == BusMode::kFd) send_group_setpoints(b, now_ns);
    else send_classic_setpoints(b);
    if (hb_due)
      if (CanFrame* f = push(b)) make_heartbeat(*f, bm.mode, hb_counter_, uint8_t(state_));
  }
  if (hb_due) ++hb_counter_;
  if (estop_left_ > 0 && !estop_sent_now_) --estop_left_;
  estop_sent_now_ = false;
  pending_cmd_ = 0;
}

// CAN FD: one group frame per group of the bus, a slot per joint.
void Bridge::send_group_setpoints(int bus, int64_t now_ns) noexcept {
  const BusModel& bm = m_.buses[size_t(bus)];
  for (int gi = 0; gi < bm.n_groups; ++gi) {
    const int g = bm.groups[size_t(gi)];
    CanFrame* f = push(bus);
    if (!f) break;
    begin_group(*f, g, seq_, uint32_t(now_ns / 1000));
    for (int s = 0; s < kSlotsPerGroup; ++s) {
      const int node = g * kSlotsPerGroup + s + 1;
      if (node > kMaxNodeId) break;
      const int j = bm.joint_of_node[size_t(node)];
      if (j < 0) continue;
      encode_setpoint_slot(m_.joints[size_t(j)].ranges, sent_[size_t(j)], uint8_t(seq_ & 0xF), group_slot(*f, s));
    }
  }
}

// Classic CAN: one 8-byte frame per joint of the bus.
void Bridge::send_classic_setpoints(int bus) noexcept {
  const BusModel& bm = m_.buses[size_t(bus)];
  for (int node = 1; node <= kMaxNodeId; ++node) {
    const int j = bm.joint_of_node[size_t(node)];
    if (j < 0) continue;
    CanFrame* f = push(bus);
    if (!f) break;
    *f = CanFrame{};
    f->id = can_id::kSetpoint + uint32_t(node);
    f->len = kSlotLen;
    encode_setpoint_slot(m_.joints[size_t(j)].ranges, sent_[size_t(j)], uint8_t(seq_ & 0xF), f->data);
  }
}

void Bridge::request_estop(int64_t now_ns) noexcept {
  causes_ |= cause::kEStopRequest;
  transition(BridgeState::kEStop, now_ns, cause::kEStopRequest, -1, -1, 0);
  for (int b = 0; b < m_.n_buses; ++b)
    if (CanFrame* f = push(b)) make_estop(*f, m_.buses[size_t(b)].mode, 1);
  estop_left_ = m_.estop_repeats - 1;
  estop_sent_now_ = true;
  now_ns_ = now_ns;
}

bool Bridge::request_enable(int64_t now_ns) noexcept {
  int joint = -1;
  const uint32_t c = current_causes(now_ns, &joint);
  if (c != 0) {
    log(Event{now_ns, state_, state_, cause::kEnableRefused, int16_t(joint), -1, c});
    return false;
  }
  causes_ = 0;
  estop_left_ = 0;
  pending_cmd_ = uint32_t(Command::kEnable);
  transition(BridgeState::kActive, now_ns, cause::kEnableRequest, -1, -1, 0);
  return true;
}

void Bridge::request_disable(int64_t now_ns) noexcept {
  pending_cmd_ = uint32_t(Command::kDisable);
  transition(BridgeState::kDisabled, now_ns, cause::kDisableRequest, -1, -1, 0);
}

}  // namespace fb
