// libFuzzer target: arbitrary frames into the device-side JointDriver of every TALOS joint.
// Properties (trap on violation): no crash; an accepted setpoint is inside the joint's limits;
// every frame the driver calls malformed is counted (counter +1) and nothing else is. Prints the
// frame counts by outcome at exit.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "firmware_bridge/joint_driver.hpp"
#include "fuzz_limits.hpp"

using namespace fb;

namespace {
JointDriver g_drv[2 * kFuzzJoints];  // every joint once as FD node, once as classic node
uint64_t g_outcome[6];
uint64_t g_frames;

void report() {
  std::printf("fuzz_device_decoder: %llu frames: ignored %llu, setpoint %llu, heartbeat %llu, command %llu, "
              "estop %llu, malformed %llu (all counted by the drivers)\n",
              (unsigned long long)g_frames, (unsigned long long)g_outcome[0], (unsigned long long)g_outcome[1],
              (unsigned long long)g_outcome[2], (unsigned long long)g_outcome[3], (unsigned long long)g_outcome[4],
              (unsigned long long)g_outcome[5]);
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  for (int j = 0; j < kFuzzJoints; ++j)
    for (int m = 0; m < 2; ++m) {
      JointDriverConfig c;
      c.ranges = make_ranges(kFuzzLimits[j]);
      c.mode = m ? BusMode::kClassic : BusMode::kFd;
      c.node_id = uint8_t(1 + j % 7);
      g_drv[2 * j + m] = JointDriver(c);
    }
  std::atexit(report);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  CanFrame f;
  f.id = (uint32_t(data[0]) << 8 | data[1]) & 0x7FF;
  f.flags = data[2] & 3;
  f.len = uint8_t(data[3] % 65);  // any length, valid for the frame type or not
  const size_t n = size - 4 < f.len ? size - 4 : f.len;
  std::memcpy(f.data, data + 4, n);
  ++g_frames;
  for (JointDriver& d : g_drv) {
    const uint32_t before = d.counters().malformed;
    const RxResult r = d.on_frame(f, g_frames * 1000);
    const uint32_t after = d.counters().malformed;
    if ((r == RxResult::kMalformed) != (after == before + 1)) __builtin_trap();
    if (r == RxResult::kSetpoint) {
      const Setpoint& s = d.setpoint();
      const JointLimits& l = d.config().ranges.limits;
      if (!(s.q >= l.q_lower && s.q <= l.q_upper && s.v >= -l.v_max && s.v <= l.v_max && s.tau_ff >= -l.tau_max &&
            s.tau_ff <= l.tau_max && s.kp >= 0 && s.kp <= l.kp_max && s.kd >= 0 && s.kd <= l.kd_max))
        __builtin_trap();
    }
    const float tau = d.step(g_frames * 1000 + 500, 0.1f, -0.2f);
    if (!(tau >= -d.config().ranges.limits.tau_max && tau <= d.config().ranges.limits.tau_max)) __builtin_trap();
    CanFrame out;
    d.pop_fault(out);
    if (&d == &g_drv[0]) ++g_outcome[int(r)];
  }
  return 0;
}
