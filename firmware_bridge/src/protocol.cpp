// Frame layouts of the joint bus protocol (see protocol.hpp). No heap, no exceptions, no OS calls.
#include "firmware_bridge/protocol.hpp"

#include <cmath>

namespace fb {
namespace {

float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
bool finite(float x) { return x == x && x - x == 0.f; }

void put_u64(uint8_t* p, uint64_t v) {
  for (int i = 7; i >= 0; --i) { p[i] = uint8_t(v); v >>= 8; }
}
uint64_t get_u64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}
uint32_t field(uint64_t w, int shift, int bits) { return uint32_t((w >> shift) & ((1ull << bits) - 1)); }

void init(CanFrame& f, uint32_t id, BusMode mode, uint8_t len) {
  f = CanFrame{};
  f.id = id;
  f.len = len;
  f.flags = mode == BusMode::kFd ? uint8_t(kFlagFd | kFlagBrs) : uint8_t(0);
}

}  // namespace

JointRanges make_ranges(const JointLimits& lim, float pos_margin, float over_range) {
  JointRanges r;
  r.limits = lim;
  r.q = {lim.q_lower - pos_margin, lim.q_upper + pos_margin, 16};
  r.v = {-over_range * lim.v_max, over_range * lim.v_max, 12};
  r.tau = {-over_range * lim.tau_max, over_range * lim.tau_max, 12};
  r.kp = {0.f, lim.kp_max, 10};
  r.kd = {0.f, lim.kd_max, 10};
  return r;
}

bool clamp_to_limits(const JointLimits& lim, Setpoint& sp) {
  const Setpoint in = sp;
  sp.q = finite(sp.q) ? clampf(sp.q, lim.q_lower, lim.q_upper) : lim.q_lower;
  sp.v = finite(sp.v) ? clampf(sp.v, -lim.v_max, lim.v_max) : 0.f;
  sp.tau_ff = finite(sp.tau_ff) ? clampf(sp.tau_ff, -lim.tau_max, lim.tau_max) : 0.f;
  sp.kp = finite(sp.kp) && finite(in.q) ? clampf(sp.kp, 0.f, lim.kp_max) : 0.f;
  sp.kd = finite(sp.kd) ? clampf(sp.kd, 0.f, lim.kd_max) : 0.f;
  return !(in.q == sp.q && in.v == sp.v && in.tau_ff == sp.tau_ff && in.kp == sp.kp && in.kd == sp.kd);
}

Setpoint split_feedback(const JointLimits& lim, float u, float q_ref, float v_ref, float kp, float kd, float q_meas,
                        float v_meas) {
  Setpoint sp{q_ref, v_ref, 0.f, kp, kd};
  clamp_to_limits(lim, sp);  // what the driver will apply
  sp.tau_ff = u - sp.kp * (sp.q - q_meas) - sp.kd * (sp.v - v_meas);
  if (!(std::fabs(sp.tau_ff) <= lim.tau_max)) {
    sp.kp = sp.kd = 0.f;
    sp.tau_ff = u;
  }
  return sp;
}

void encode_setpoint_slot(const JointRanges& r, const Setpoint& sp, uint8_t seq4, uint8_t out[8]) {
  const uint64_t w = (uint64_t(r.q.encode(sp.q)) << 48) | (uint64_t(r.v.encode(sp.v)) << 36) |
                     (uint64_t(r.tau.encode(sp.tau_ff)) << 24) | (uint64_t(r.kp.encode(sp.kp)) << 14) |
                     (uint64_t(r.kd.encode(sp.kd)) << 4) | uint64_t(seq4 & 0xF);
  put_u64(out, w);
}

Setpoint decode_setpoint_slot(const JointRanges& r, const uint8_t in[8], uint8_t* seq4, bool* clamped) {
  const uint64_t w = get_u64(in);
  Setpoint sp;
  sp.q = r.q.decode(field(w, 48, 16));
  sp.v = r.v.decode(field(w, 36, 12));
  sp.tau_ff = r.tau.decode(field(w, 24, 12));
  sp.kp = r.kp.decode(field(w, 14, 10));
  sp.kd = r.kd.decode(field(w, 4, 10));
  const bool c = clamp_to_limits(r.limits, sp);
  if (seq4) *seq4 = uint8_t(w & 0xF);
  if (clamped) *clamped = c;
  return sp;
}

void encode_feedback(const JointRanges& r, const Feedback& fb, uint8_t out[8]) {
  const uint64_t w = (uint64_t(r.q.encode(fb.q)) << 48) | (uint64_t(r.v.encode(fb.v)) << 36) |
                     (uint64_t(r.tau.encode(fb.tau)) << 24) |
                     (uint64_t(kTemperatureRange.encode(fb.temperature)) << 16) |
                     (uint64_t(fb.status) << 8) | uint64_t(fb.seq_echo);
  put_u64(out, w);
}

Feedback decode_feedback(const JointRanges& r, const uint8_t in[8]) {
  const uint64_t w = get_u64(in);
  Feedback fb;
  fb.q = r.q.decode(field(w, 48, 16));
  fb.v = r.v.decode(field(w, 36, 12));
  fb.tau = r.tau.decode(field(w, 24, 12));
  fb.temperature = kTemperatureRange.decode(field(w, 16, 8));
  fb.status = uint8_t(field(w, 8, 8));
  fb.seq_echo = uint8_t(field(w, 0, 8));
  return fb;
}

void make_estop(CanFrame& f, BusMode mode, uint8_t reason) {
  init(f, can_id::kEStop, mode, 2);
  f.data[0] = kEStopMagic;
  f.data[1] = reason;
}

void make_heartbeat(CanFrame& f, BusMode mode, uint8_t counter, uint8_t host_state) {
  init(f, can_id::kHeartbeat, mode, 2);
  f.data[0] = counter;
  f.data[1] = host_state;
}

void make_command(CanFrame& f, BusMode mode, int node_id, Command cmd) {
  init(f, can_id::kCommand + uint32_t(node_id), mode, 2);
  f.data[0] = uint8_t(cmd);
  f.data[1] = 0;
}

void make_fault(CanFrame& f, BusMode mode, int node_id, FaultCode code, uint8_t driver_state,
                uint16_t malformed, uint32_t detail) {
  init(f, can_id::kFault + uint32_t(node_id), mode, 8);
  f.data[0] = uint8_t(code);
  f.data[1] = driver_state;
  put_u16(f.data + 2, malformed);
  put_u32(f.data + 4, detail);
}

bool parse_fault(const CanFrame& f, FaultReport& out) {
  if (f.len != 8 || f.data[0] == 0 || f.data[0] > uint8_t(FaultCode::kOverTemperature)) return false;
  out.code = FaultCode(f.data[0]);
  out.driver_state = f.data[1];
  out.malformed = get_u16(f.data + 2);
  out.detail = get_u32(f.data + 4);
  return true;
}

void begin_group(CanFrame& f, int group, uint16_t seq, uint32_t host_time_us) {
  init(f, can_id::kSetpointGroup + uint32_t(group), BusMode::kFd, kGroupHeaderLen);
  put_u16(f.data, seq);
  f.data[2] = 0;  // slot mask
  f.data[3] = 0;  // flags (reserved)
  put_u32(f.data + 4, host_time_us);
}

uint8_t* group_slot(CanFrame& f, int slot) {
  f.data[2] = uint8_t(f.data[2] | (1u << slot));
  const int need = kGroupHeaderLen + kSlotLen * (slot + 1);
  if (f.len < need) f.len = fd_round_len(need);
  return f.data + kGroupHeaderLen + kSlotLen * slot;
}

}  // namespace fb
