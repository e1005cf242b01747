// Encoding and decoding of every TALOS joint's frames, without sockets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "firmware_bridge/protocol.hpp"
#include "talos_fixture.hpp"

using namespace fb;

namespace {
constexpr double kRel = 1e-5;  // float rounding on top of the half-step bound
double tol(const FixedRange& r, float x) { return 0.5 * r.step() + kRel * (1.0 + std::fabs(x)); }
}  // namespace

TEST(Protocol, EveryJointSetpointRoundTripsAtTheExtremesOfEveryField) {
  const BridgeModel& m = test::talos_model();
  ASSERT_EQ(m.n_joints, 32);
  for (int j = 0; j < m.n_joints; ++j) {
    const JointRanges& r = m.joints[size_t(j)].ranges;
    const JointLimits& l = r.limits;
    for (int corner = 0; corner < 32; ++corner) {
      Setpoint sp;
      sp.q = (corner & 1) ? l.q_upper : l.q_lower;
      sp.v = (corner & 2) ? l.v_max : -l.v_max;
      sp.tau_ff = (corner & 4) ? l.tau_max : -l.tau_max;
      sp.kp = (corner & 8) ? l.kp_max : 0.f;
      sp.kd = (corner & 16) ? l.kd_max : 0.f;
      uint8_t buf[8];
      encode_setpoint_slot(r, sp, uint8_t(corner & 0xF), buf);
      uint8_t seq = 0xFF;
      bool clamped = true;
      const Setpoint d = decode_setpoint_slot(r, buf, &seq, &clamped);
      EXPECT_EQ(seq, corner & 0xF);
      EXPECT_NEAR(d.q, sp.q, tol(r.q, sp.q)) << j;
      EXPECT_NEAR(d.v, sp.v, tol(r.v, sp.v)) << j;
      EXPECT_NEAR(d.tau_ff, sp.tau_ff, tol(r.tau, sp.tau_ff)) << j;
      EXPECT_NEAR(d.kp, sp.kp, tol(r.kp, sp.kp)) << j;
      EXPECT_NEAR(d.kd, sp.kd, tol(r.kd, sp.kd)) << j;
      // Decoded values never leave the limits, even where quantisation would round past them.
      EXPECT_GE(d.q, l.q_lower); EXPECT_LE(d.q, l.q_upper);
      EXPECT_LE(std::fabs(d.v), l.v_max); EXPECT_LE(std::fabs(d.tau_ff), l.tau_max);
    }
  }
}

TEST(Protocol, SetpointQuantisationWithinHalfStepOverTheRange) {
  const BridgeModel& m = test::talos_model();
  for (int j = 0; j < m.n_joints; ++j) {
    const JointRanges& r = m.joints[size_t(j)].ranges;
    const JointLimits& l = r.limits;
    for (int i = 0; i <= 2000; ++i) {
      const float a = float(i) / 2000.f;
      Setpoint sp{l.q_lower + a * (l.q_upper - l.q_lower), (2 * a - 1) * l.v_max, (1 - 2 * a) * l.tau_max,
                  a * l.kp_max, (1 - a) * l.kd_max};
      uint8_t buf[8];
      encode_setpoint_slot(r, sp, 0, buf);
      const Setpoint d = decode_setpoint_slot(r, buf, nullptr, nullptr);
      ASSERT_NEAR(d.q, sp.q, tol(r.q, sp.q));
      ASSERT_NEAR(d.v, sp.v, tol(r.v, sp.v));
      ASSERT_NEAR(d.tau_ff, sp.tau_ff, tol(r.tau, sp.tau_ff));
      ASSERT_NEAR(d.kp, sp.kp, tol(r.kp, sp.kp));
      ASSERT_NEAR(d.kd, sp.kd, tol(r.kd, sp.kd));
    }
  }
}

TEST(Protocol, OutOfRangeSetpointSaturatesToTheLimitNotWraps) {
  const JointRanges& r = test::talos_model().joints[0].ranges;
  const JointLimits& l = r.limits;
  for (float s : {1.0f, -1.0f}) {
    Setpoint sp{s * 100.f, s * 1e4f, s * 1e5f, s > 0 ? 1e6f : -5.f, s > 0 ? 1e6f : -5.f};
    uint8_t buf[8];
    encode_setpoint_slot(r, sp, 0, buf);
    bool clamped = false;
    const Setpoint d = decode_setpoint_slot(r, buf, nullptr, &clamped);
    EXPECT_TRUE(clamped);  // the code saturated at the range end, beyond the limit
    EXPECT_FLOAT_EQ(d.q, s > 0 ? l.q_upper : l.q_lower);
    EXPECT_FLOAT_EQ(d.v, s * l.v_max);
    EXPECT_FLOAT_EQ(d.tau_ff, s * l.tau_max);
    EXPECT_NEAR(d.kp, s > 0 ? l.kp_max : 0.f, 1e-4);
  }
}

TEST(Protocol, FeedbackRoundTripsIncludingBeyondTheLimitsAndSaturatesPastTheRange) {
  const BridgeModel& m = test::talos_model();
  for (int j = 0; j < m.n_joints; ++j) {
    const JointRanges& r = m.joints[size_t(j)].ranges;
    for (float a : {0.f, 0.001f, 0.5f, 0.999f, 1.f}) {
      Feedback f{r.q.lo + a * (r.q.hi - r.q.lo), r.v.lo + a * (r.v.hi - r.v.lo), r.tau.hi - a * (r.tau.hi - r.tau.lo),
                 -40.f + a * 255.f, uint8_t(a * 255), uint8_t(a * 200)};
      uint8_t buf[8];
      encode_feedback(r, f, buf);
      const Feedback d = decode_feedback(r, buf);
      EXPECT_NEAR(d.q, f.q, tol(r.q, f.q));
      EXPECT_NEAR(d.v, f.v, tol(r.v, f.v));
      EXPECT_NEAR(d.tau, f.tau, tol(r.tau, f.tau));
      EXPECT_NEAR(d.temperature, f.temperature, 0.5 + 1e-4);
      EXPECT_EQ(d.status, f.status);
      EXPECT_EQ(d.seq_echo, f.seq_echo);
    }
    Feedback wild{1e9f, -1e9f, NAN, 1e4f, 0, 0};
    uint8_t buf[8];
    encode_feedback(r, wild, buf);
    const Feedback d = decode_feedback(r, buf);
    EXPECT_FLOAT_EQ(d.q, r.q.decode(r.q.max_code()));
    EXPECT_FLOAT_EQ(d.v, r.v.lo);
    EXPECT_FLOAT_EQ(d.tau, r.tau.lo);
    EXPECT_NEAR(d.temperature, 215.f, 1e-3);
  }
}

TEST(Protocol, NonFiniteSetpointFieldsBecomeHarmless) {
  const JointLimits& l = test::talos_model().joints[0].ranges.limits;
  Setpoint sp{NAN, INFINITY, -INFINITY, 50.f, NAN};
  EXPECT_TRUE(clamp_to_limits(l, sp));
  EXPECT_EQ(sp.q, l.q_lower);
  EXPECT_EQ(sp.kp, 0.f);  // no pull towards a position that was never asked for
  EXPECT_EQ(sp.v, 0.f);
  EXPECT_EQ(sp.tau_ff, 0.f);
  EXPECT_EQ(sp.kd, 0.f);
  Setpoint ok{0.1f, 0.f, 0.f, 50.f, 1.f};
  EXPECT_FALSE(clamp_to_limits(l, ok));
}

TEST(Protocol, GroupFrameLayout) {
  CanFrame f;
  begin_group(f, 0, 0xBEEF, 0x01020304u);
  EXPECT_EQ(f.id, can_id::kSetpointGroup);
  EXPECT_EQ(f.len, 8);
  EXPECT_TRUE(f.flags & kFlagFd);
  group_slot(f, 0);
  EXPECT_EQ(f.len, 16);
  group_slot(f, 3);
  EXPECT_EQ(f.len, 48);  // 8 + 32 = 40 rounds up to the FD length 48
  group_slot(f, 6);
  EXPECT_EQ(f.len, 64);
  EXPECT_EQ(f.data[2], 0b1001001);
  EXPECT_EQ(group_seq(f), 0xBEEF);
  EXPECT_EQ(get_u32(f.data + 4), 0x01020304u);
  EXPECT_EQ(group_of(1), 0); EXPECT_EQ(slot_of(7), 6); EXPECT_EQ(group_of(8), 1); EXPECT_EQ(slot_of(63), 6);
}

TEST(Protocol, FaultAndControlFrames) {
  CanFrame f;
  make_fault(f, BusMode::kFd, 5, FaultCode::kHostTimeout, 2, 7, 70000);
  EXPECT_EQ(f.id, can_id::kFault + 5);
  FaultReport r;
  ASSERT_TRUE(parse_fault(f, r));
  EXPECT_EQ(r.code, FaultCode::kHostTimeout);
  EXPECT_EQ(r.malformed, 7);
  EXPECT_EQ(r.detail, 70000u);
  f.data[0] = 99;
  EXPECT_FALSE(parse_fault(f, r));
  make_estop(f, BusMode::kClassic, 3);
  EXPECT_EQ(f.id, 0u);
  EXPECT_EQ(f.data[0], kEStopMagic);
  EXPECT_EQ(f.flags, 0);
  EXPECT_TRUE(fd_valid_len(12));
  EXPECT_FALSE(fd_valid_len(13));
  EXPECT_EQ(fd_round_len(13), 16);
}

#include "firmware_bridge/transport.hpp"

TEST(Protocol, KernelFrameConversionAndErrorFrames) {
  CanFrame f;
  begin_group(f, 1, 3, 0);
  group_slot(f, 4);
  alignas(8) unsigned char k[72];
  ASSERT_EQ(to_kernel(f, k), 72);  // CANFD_MTU
  CanFrame back;
  BusError e = BusError::kNone;
  ASSERT_TRUE(from_kernel(k, 72, back, e));
  EXPECT_EQ(back.id, f.id);
  EXPECT_EQ(back.len, f.len);
  EXPECT_EQ(back.flags, kFlagFd | kFlagBrs);
  make_heartbeat(f, BusMode::kClassic, 9, 1);
  ASSERT_EQ(to_kernel(f, k), 16);  // CAN_MTU
  ASSERT_TRUE(from_kernel(k, 16, back, e));
  EXPECT_EQ(back.flags, 0);
  EXPECT_EQ(back.data[0], 9);
  // Error frames as a controller driver reports them (linux/can/error.h).
  auto err_frame = [&](uint32_t id, uint8_t d1) {
    std::memset(k, 0, sizeof k);
    id |= 0x20000000u;  // CAN_ERR_FLAG
    std::memcpy(k, &id, 4);
    k[4] = 8;
    k[8 + 1] = d1;
    CanFrame x;
    BusError err = BusError::kNone;
    EXPECT_FALSE(from_kernel(k, 16, x, err));
    return err;
  };
  EXPECT_EQ(err_frame(0x40, 0), BusError::kBusOff);           // CAN_ERR_BUSOFF
  EXPECT_EQ(err_frame(0x04, 0x10), BusError::kErrorPassive);  // CAN_ERR_CRTL, RX_PASSIVE
  EXPECT_EQ(err_frame(0x04, 0x08), BusError::kErrorWarning);  // CAN_ERR_CRTL, TX_WARNING
  EXPECT_EQ(err_frame(0x100, 0), BusError::kRestarted);       // CAN_ERR_RESTARTED
}
