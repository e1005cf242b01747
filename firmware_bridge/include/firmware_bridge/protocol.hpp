// The TALOS joint bus protocol: identifiers, per-joint fixed-point ranges, and frame layouts.
//
// Frame identifiers (11-bit, lower = higher priority):
//   0x000            emergency stop, host -> all nodes       [0xE5, reason]
//   0x008            heartbeat, host -> all nodes            [counter, host_state]
//   0x010 + g        CAN FD setpoint group g (nodes 7g+1 .. 7g+7), host -> nodes
//                    [seq u16][slot mask u8][flags u8][host time us u32] + 7 x 8-byte setpoint slots
//   0x080 + node     fault report, node -> host              [code, driver state, malformed u16, detail u32]
//   0x100 + node     classic setpoint, host -> node          one 8-byte setpoint slot
//   0x200 + node     joint state feedback, node -> host      8 bytes (see Feedback)
//   0x300 + node     command, host -> node (node 0: every node on the bus) [cmd, arg]
// Node IDs are 1..63 per bus. All multi-byte fields are big-endian.
//
// Setpoint slot (64 bits, MSB first): q 16 | v 12 | tau_ff 12 | kp 10 | kd 10 | seq 4
// Feedback      (64 bits, MSB first): q 16 | v 12 | tau 12 | temperature 8 | status 8 | seq echo 8
// Ranges per joint come from the URDF limits (see JointRanges); the decoders never return a
// setpoint outside the joint's limits (q in [lower, upper], |v| <= vmax, |tau| <= effort).
#pragma once
#include <cstdint>

#include "firmware_bridge/can_frame.hpp"
#include "firmware_bridge/fixed_point.hpp"

namespace fb {

namespace can_id {
inline constexpr uint32_t kEStop = 0x000;
inline constexpr uint32_t kHeartbeat = 0x008;
inline constexpr uint32_t kSetpointGroup = 0x010;  // + group (0..8)
inline constexpr uint32_t kFault = 0x080;          // + node
inline constexpr uint32_t kSetpoint = 0x100;       // + node
inline constexpr uint32_t kFeedback = 0x200;       // + node
inline constexpr uint32_t kCommand = 0x300;        // + node, 0 = broadcast
}  // namespace can_id

inline constexpr int kMaxNodeId = 63;
inline constexpr int kSlotsPerGroup = 7;  // 8-byte header + 7 x 8-byte slots = 64 bytes
inline constexpr int kGroupHeaderLen = 8;
inline constexpr int kSlotLen = 8;
inline constexpr int kMaxGroups = (kMaxNodeId + kSlotsPerGroup - 1) / kSlotsPerGroup;  // 9
inline constexpr uint8_t kEStopMagic = 0xE5;

constexpr int group_of(int node_id) { return (node_id - 1) / kSlotsPerGroup; }
constexpr int slot_of(int node_id) { return (node_id - 1) % kSlotsPerGroup; }

enum class BusMode : uint8_t { kClassic, kFd };

enum class Command : uint8_t { kEnable = 1, kDisable = 2 };

// Fault codes carried by fault reports (node -> host).
enum class FaultCode : uint8_t {
  kNone = 0,
  kHostTimeout = 1,      // no heartbeat or setpoint within the driver's timeout -> damping
  kEStop = 2,            // emergency stop received
  kMalformedFrames = 3,  // detail = count of malformed frames since start
  kOverTemperature = 4,
};

// Feedback status bits.
namespace status {
inline constexpr uint8_t kEnabled = 1u << 0;
inline constexpr uint8_t kDamping = 1u << 1;
inline constexpr uint8_t kEStop = 1u << 2;
inline constexpr uint8_t kFault = 1u << 3;
inline constexpr uint8_t kHostTimeout = 1u << 4;
inline constexpr uint8_t kTorqueSaturated = 1u << 5;
inline constexpr uint8_t kSetpointClamped = 1u << 6;
}  // namespace status

// Physical limits of one joint (from the URDF) and the gain ceilings (from the bus config).
struct JointLimits {
  float q_lower = 0.f, q_upper = 0.f;  // rad
  float v_max = 0.f;                   // rad/s
  float tau_max = 0.f;                 // N m
  float kp_max = 0.f;                  // N m / rad
  float kd_max = 0.f;                  // N m s / rad
};

// Fixed-point ranges of one joint's fields. The position, velocity and torque ranges extend past
// the limits so that feedback can report a joint slightly outside them; setpoints are clamped to
// the limits themselves.
struct JointRanges {
  JointLimits limits;
  FixedRange q, v, tau, kp, kd;
};

// pos_margin: rad added on both sides of [lower, upper]; over_range: factor on v_max and tau_max.
JointRanges make_ranges(const JointLimits& lim, float pos_margin = 0.1f, float over_range = 1.25f);

inline constexpr FixedRange kTemperatureRange{-40.f, 215.f, 8};  // degC, 1 degC steps

struct Setpoint {
  float q = 0.f, v = 0.f, tau_ff = 0.f, kp = 0.f, kd = 0.f;
};

struct Feedback {
  float q = 0.f, v = 0.f, tau = 0.f, temperature = 0.f;
  uint8_t status = 0;
  uint8_t seq_echo = 0;
};

// Clamps every field to the joint's limits. Non-finite fields become 0 (v, tau_ff, kp, kd); a
// non-finite q has no safe value, so it becomes q_lower with kp = 0 (no pull towards it). The host
// rejects non-finite policy output before (safe mode); this is the last line of defence.
// Returns true if anything was changed.
bool clamp_to_limits(const JointLimits& lim, Setpoint& sp);

// The setpoint that makes a driver output torque u at the measured (q_meas, v_meas): its PD about
// (q_ref, v_ref) gets the gains kp, kd as far as clamp_to_limits lets them through (gains,
// position and velocity clamped to the joint's limits; a negative gain is 0) and tau_ff carries
// the rest of u, so that tau_ff + kp (q - q_meas) + kd (v - v_meas) = u after the clamp. A gain
// above its ceiling would otherwise lose its excess times the error (up to 90 N m on TALOS's hips
// in the paper scenario). If that tau_ff would leave [-tau_max, tau_max], the driver gets u alone
// (kp = kd = 0). The host's policy followers (PlanPolicy, the simulator's) build setpoints with it.
Setpoint split_feedback(const JointLimits& lim, float u, float q_ref, float v_ref, float kp, float kd, float q_meas,
                        float v_meas);

void encode_setpoint_slot(const JointRanges& r, const Setpoint& sp, uint8_t seq4, uint8_t out[8]);
// Decodes and clamps to limits; *clamped set when the code lay outside the limits.
Setpoint decode_setpoint_slot(const JointRanges& r, const uint8_t in[8], uint8_t* seq4, bool* clamped);

void encode_feedback(const JointRanges& r, const Feedback& fb, uint8_t out[8]);
Feedback decode_feedback(const JointRanges& r, const uint8_t in[8]);

// Whole frames ---------------------------------------------------------------------------------
void make_estop(CanFrame& f, BusMode mode, uint8_t reason);
void make_heartbeat(CanFrame& f, BusMode mode, uint8_t counter, uint8_t host_state);
void make_command(CanFrame& f, BusMode mode, int node_id, Command cmd);
void make_fault(CanFrame& f, BusMode mode, int node_id, FaultCode code, uint8_t driver_state,
                uint16_t malformed, uint32_t detail);

// Group frame header (CAN FD mode). begin_group clears the frame; add_slot places one joint.
void begin_group(CanFrame& f, int group, uint16_t seq, uint32_t host_time_us);
uint8_t* group_slot(CanFrame& f, int slot);  // marks the slot present and extends len
inline uint16_t group_seq(const CanFrame& f) { return static_cast<uint16_t>((f.data[0] << 8) | f.data[1]); }

struct FaultReport {
  FaultCode code = FaultCode::kNone;
  uint8_t driver_state = 0;
  uint16_t malformed = 0;
  uint32_t detail = 0;
};
bool parse_fault(const CanFrame& f, FaultReport& out);

// Big-endian helpers.
inline void put_u16(uint8_t* p, uint16_t v) { p[0] = uint8_t(v >> 8); p[1] = uint8_t(v); }
inline void put_u32(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v >> 24); p[1] = uint8_t(v >> 16); p[2] = uint8_t(v >> 8); p[3] = uint8_t(v);
}
inline uint16_t get_u16(const uint8_t* p) { return uint16_t((p[0] << 8) | p[1]); }
inline uint32_t get_u32(const uint8_t* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

}  // namespace fb
