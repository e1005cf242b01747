// Device-side driver logic: PD law, saturation, addressing, watchdog, e-stop, malformed frames.
#include <gtest/gtest.h>

#include "firmware_bridge/joint_driver.hpp"
#include "talos_fixture.hpp"

using namespace fb;

namespace {
JointDriverConfig cfg_for(int joint, BusMode mode, int node) {
  JointDriverConfig c;
  c.ranges = test::talos_model().joints[size_t(joint)].ranges;
  c.mode = mode;
  c.node_id = uint8_t(node);
  c.heartbeat_timeout_us = 20000;
  c.damping_kd = 2.f;
  return c;
}
CanFrame group_with(const JointRanges& r, int node, const Setpoint& sp, uint16_t seq) {
  CanFrame f;
  begin_group(f, group_of(node), seq, 0);
  encode_setpoint_slot(r, sp, uint8_t(seq & 0xF), group_slot(f, slot_of(node)));
  return f;
}
CanFrame enable_frame(BusMode mode, int node) {
  CanFrame f;
  make_command(f, mode, node, Command::kEnable);
  return f;
}
}  // namespace

TEST(JointDriver, PdLawWithFeedForwardAndSaturation) {
  const int j = test::talos_config().joint_index("leg_left_4_joint");  // tau_max 300
  JointDriver d(cfg_for(j, BusMode::kFd, 4));
  const JointRanges& r = d.config().ranges;
  EXPECT_FLOAT_EQ(d.step(0, 0.f, 0.f), 0.f);  // disabled: no torque
  ASSERT_EQ(d.on_frame(enable_frame(BusMode::kFd, 0), 10), RxResult::kCommand);  // broadcast enable
  EXPECT_EQ(d.state(), DriverState::kActive);
  Setpoint sp{1.0f, 0.5f, 10.f, 100.f, 5.f};
  ASSERT_EQ(d.on_frame(group_with(r, 4, sp, 1), 20), RxResult::kSetpoint);
  const Setpoint& got = d.setpoint();
  const float q = 0.9f, v = 0.1f;
  const float expect = got.tau_ff + got.kp * (got.q - q) + got.kd * (got.v - v);
  EXPECT_NEAR(d.step(30, q, v), expect, 1e-4);
  EXPECT_NEAR(expect, 10 + 100 * 0.1 + 5 * 0.4, 0.5);  // and that is close to the unquantised law
  // Far from the target: saturates at the URDF effort limit.
  EXPECT_FLOAT_EQ(d.step(40, -3.0f, 0.f), 300.f);  // 10 + 100 * 4 + 5 * 0.5 > 300
  EXPECT_TRUE(d.status_bits() & status::kTorqueSaturated);
}

TEST(JointDriver, OnlyItsOwnSlotAndNode) {
  const int j = test::talos_config().joint_index("arm_left_3_joint");
  JointDriver d(cfg_for(j, BusMode::kFd, 3));
  const JointRanges& r = d.config().ranges;
  EXPECT_EQ(d.on_frame(group_with(r, 2, Setpoint{}, 1), 0), RxResult::kIgnored);  // slot of node 2 only
  EXPECT_EQ(d.on_frame(group_with(r, 10, Setpoint{}, 1), 0), RxResult::kIgnored);  // other group
  EXPECT_EQ(d.on_frame(enable_frame(BusMode::kFd, 4), 0), RxResult::kIgnored);
  EXPECT_EQ(d.on_frame(group_with(r, 3, Setpoint{}, 1), 0), RxResult::kSetpoint);
  EXPECT_EQ(d.counters().malformed, 0u);
}

TEST(JointDriver, SequenceGapsCounted) {
  JointDriver d(cfg_for(0, BusMode::kFd, 1));
  const JointRanges& r = d.config().ranges;
  for (uint16_t s : {1, 2, 3, 5, 6, 6})
    d.on_frame(group_with(r, 1, Setpoint{}, s), s);
  EXPECT_EQ(d.counters().setpoints, 6u);
  EXPECT_EQ(d.counters().seq_gaps, 2u);  // 3 -> 5 and 6 -> 6
}

TEST(JointDriver, HeartbeatTimeoutDampsAndLatchesUntilEnable) {
  JointDriver d(cfg_for(0, BusMode::kFd, 1));
  const JointRanges& r = d.config().ranges;
  d.on_frame(enable_frame(BusMode::kFd, 1), 0);
  d.on_frame(group_with(r, 1, Setpoint{0.f, 0.f, 0.f, 50.f, 1.f}, 1), 1000);
  CanFrame hb;
  make_heartbeat(hb, BusMode::kFd, 0, 1);
  d.on_frame(hb, 5000);
  d.step(25000, 0.f, 0.f);  // 20 ms after the heartbeat exactly: still active
  EXPECT_EQ(d.state(), DriverState::kActive);
  d.step(25001, 0.f, 1.f);
  EXPECT_EQ(d.state(), DriverState::kDamping);
  EXPECT_EQ(d.state_change_us(), 25001u);
  EXPECT_FLOAT_EQ(d.step(25002, 0.5f, 1.f), -2.f);  // -kd_damp v, whatever the setpoint says
  CanFrame fault;
  ASSERT_TRUE(d.pop_fault(fault));
  FaultReport rep;
  ASSERT_TRUE(parse_fault(fault, rep));
  EXPECT_EQ(rep.code, FaultCode::kHostTimeout);
  EXPECT_FALSE(d.pop_fault(fault));
  // Host comes back: setpoints alone do not re-enable.
  d.on_frame(group_with(r, 1, Setpoint{0.f, 0.f, 0.f, 50.f, 1.f}, 2), 30000);
  d.on_frame(hb, 30000);
  d.step(30001, 0.f, 1.f);
  EXPECT_EQ(d.state(), DriverState::kDamping);
  d.on_frame(enable_frame(BusMode::kFd, 0), 31000);
  EXPECT_EQ(d.state(), DriverState::kActive);
  EXPECT_FALSE(d.has_setpoint());  // waits for a fresh setpoint, damps until then
  EXPECT_FLOAT_EQ(d.step(31001, 0.f, 1.f), -2.f);
}

TEST(JointDriver, EStopLatches) {
  JointDriver d(cfg_for(0, BusMode::kClassic, 9));
  d.on_frame(enable_frame(BusMode::kClassic, 9), 0);
  CanFrame e;
  make_estop(e, BusMode::kClassic, 1);
  EXPECT_EQ(d.on_frame(e, 100), RxResult::kEStop);
  EXPECT_EQ(d.state(), DriverState::kEStop);
  CanFrame sp;
  sp.id = can_id::kSetpoint + 9;
  sp.len = 8;
  encode_setpoint_slot(d.config().ranges, Setpoint{0.f, 0.f, 50.f, 0.f, 0.f}, 1, sp.data);
  EXPECT_EQ(d.on_frame(sp, 200), RxResult::kSetpoint);
  EXPECT_FLOAT_EQ(d.step(300, 0.f, 0.f), 0.f);  // feed-forward ignored in e-stop
  EXPECT_EQ(d.state(), DriverState::kEStop);
}

TEST(JointDriver, MalformedFramesCountedNotApplied) {
  JointDriver d(cfg_for(0, BusMode::kClassic, 9));
  CanFrame sp;
  sp.id = can_id::kSetpoint + 9;
  sp.len = 7;  // classic setpoint must be 8 bytes
  EXPECT_EQ(d.on_frame(sp, 0), RxResult::kMalformed);
  sp.len = 8;
  sp.flags = kFlagFd;  // FD frame on a classic driver
  EXPECT_EQ(d.on_frame(sp, 0), RxResult::kMalformed);
  CanFrame e;
  make_estop(e, BusMode::kClassic, 1);
  e.data[0] = 0;  // wrong magic
  EXPECT_EQ(d.on_frame(e, 0), RxResult::kMalformed);
  CanFrame c;
  make_command(c, BusMode::kClassic, 9, Command::kEnable);
  c.data[0] = 77;
  EXPECT_EQ(d.on_frame(c, 0), RxResult::kMalformed);
  EXPECT_EQ(d.counters().malformed, 4u);
  EXPECT_FALSE(d.has_setpoint());
  EXPECT_EQ(d.state(), DriverState::kDisabled);
  // Reported on the bus: one fault report for the burst, carrying the count.
  CanFrame rep;
  ASSERT_TRUE(d.pop_fault(rep));
  FaultReport r;
  ASSERT_TRUE(parse_fault(rep, r));
  EXPECT_EQ(r.code, FaultCode::kMalformedFrames);
  EXPECT_EQ(r.malformed, 4);
  EXPECT_FALSE(d.pop_fault(rep));
  d.on_frame(sp, 50000);  // within the report period: counted, not reported again
  EXPECT_FALSE(d.pop_fault(rep));
  d.on_frame(sp, 100001);
  ASSERT_TRUE(d.pop_fault(rep));
  ASSERT_TRUE(parse_fault(rep, r));
  EXPECT_EQ(r.malformed, 6);
}

TEST(JointDriver, FeedbackCarriesStateAndSeqEcho) {
  JointDriver d(cfg_for(0, BusMode::kFd, 1));
  const JointRanges& r = d.config().ranges;
  d.on_frame(enable_frame(BusMode::kFd, 1), 0);
  d.on_frame(group_with(r, 1, Setpoint{0.1f, 0.f, 1.f, 10.f, 1.f}, 0x1234), 1);
  d.step(2, 0.f, 0.f);
  CanFrame f;
  d.make_feedback(f, 0.05f, -0.2f, 40.f);
  EXPECT_EQ(f.id, can_id::kFeedback + 1);
  const Feedback fb = decode_feedback(r, f.data);
  EXPECT_EQ(fb.seq_echo, 0x34);
  EXPECT_TRUE(fb.status & status::kEnabled);
  EXPECT_NEAR(fb.q, 0.05f, r.q.step());
  EXPECT_NEAR(fb.tau, d.last_tau(), r.tau.step());
}
