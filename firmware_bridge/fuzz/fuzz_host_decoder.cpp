// libFuzzer target: arbitrary frames into the host Bridge (feedback and fault decoding) between
// control cycles. Properties (trap on violation): no crash; decoded feedback stays inside the
// joint's encoding ranges; every sent setpoint stays inside the limits; each frame is counted as
// exactly one of feedback / fault / malformed / unknown. Prints the counts at exit.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "firmware_bridge/bridge.hpp"
#include "fuzz_limits.hpp"

using namespace fb;

namespace {
BridgeModel g_model;
SyntheticTrajectory* g_traj;
Bridge* g_bridge;
uint64_t g_frames;
int64_t g_t;

uint64_t total_rx_outcomes(int b) {
  const BusStats& s = g_bridge->bus_stats(b);
  uint64_t fbk = 0, faults = 0;
  for (int j = 0; j < g_model.n_joints; ++j)
    if (g_model.joints[size_t(j)].bus == b) {
      fbk += g_bridge->joint_stats(j).feedback;
      faults += g_bridge->joint_stats(j).faults;
    }
  return fbk + faults + s.malformed + s.unknown;
}

void report() {
  uint64_t malformed = 0, unknown = 0, fbk = 0, faults = 0;
  for (int b = 0; b < g_model.n_buses; ++b) {
    malformed += g_bridge->bus_stats(b).malformed;
    unknown += g_bridge->bus_stats(b).unknown;
  }
  for (int j = 0; j < g_model.n_joints; ++j) {
    fbk += g_bridge->joint_stats(j).feedback;
    faults += g_bridge->joint_stats(j).faults;
  }
  std::printf("fuzz_host_decoder: %llu frames: feedback %llu, fault reports %llu, malformed %llu, unknown id %llu\n",
              (unsigned long long)g_frames, (unsigned long long)fbk, (unsigned long long)faults,
              (unsigned long long)malformed, (unsigned long long)unknown);
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Two buses: FD (joints 0..6 at nodes 1..7) and classic (joints 7..13 at nodes 1..7).
  g_model.n_joints = 14;
  g_model.n_buses = 2;
  g_model.buses[0].mode = BusMode::kFd;
  g_model.buses[1].mode = BusMode::kClassic;
  for (int b = 0; b < 2; ++b) {
    g_model.buses[size_t(b)].joint_of_node.fill(-1);
    g_model.buses[size_t(b)].groups[0] = 0;
    g_model.buses[size_t(b)].n_groups = 1;
    g_model.buses[size_t(b)].n_joints = 7;
  }
  static JointLimits lims[14];
  for (int j = 0; j < 14; ++j) {
    lims[j] = kFuzzLimits[j % kFuzzJoints];
    g_model.joints[size_t(j)].ranges = make_ranges(lims[j]);
    g_model.joints[size_t(j)].bus = j / 7;
    g_model.joints[size_t(j)].node_id = 1 + j % 7;
    g_model.buses[size_t(j / 7)].joint_of_node[size_t(1 + j % 7)] = int16_t(j);
  }
  SyntheticTrajectory::Options o;
  o.overshoot = 2.f;
  g_traj = new SyntheticTrajectory(std::span<const JointLimits>(lims, 14), o);
  g_bridge = new Bridge(g_model, *g_traj);
  std::atexit(report);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 5) return 0;
  CanFrame f;
  const int bus = data[0] & 1;
  f.id = (uint32_t(data[1]) << 8 | data[2]) & 0x7FF;
  f.flags = data[3] & 3;
  f.len = uint8_t(data[4] % 65);
  const size_t n = size - 5 < f.len ? size - 5 : f.len;
  std::memcpy(f.data, data + 5, n);
  ++g_frames;
  const uint64_t before = total_rx_outcomes(bus);
  g_t += 100'000;
  g_bridge->on_frame(bus, f, g_t);
  if (total_rx_outcomes(bus) != before + 1) __builtin_trap();
  for (int j = 0; j < g_model.n_joints; ++j) {
    const JointRanges& r = g_model.joints[size_t(j)].ranges;
    const JointMeasurement& x = g_bridge->measurement(j);
    if (x.valid && !(x.q >= r.q.lo && x.q <= r.q.hi + 1e-4f && x.v >= r.v.lo && x.v <= r.v.hi + 1e-4f &&
                     x.tau >= r.tau.lo && x.tau <= r.tau.hi + 1e-3f))
      __builtin_trap();
  }
  if (g_frames % 10 == 0) {
    g_t += 1'000'000;
    g_bridge->cycle(g_t);
    if (g_frames % 1000 == 0) g_bridge->request_enable(g_t);
    for (int j = 0; j < g_model.n_joints; ++j) {
      const JointLimits& l = g_model.joints[size_t(j)].ranges.limits;
      const Setpoint& s = g_bridge->sent(j);
      if (!(s.q >= l.q_lower && s.q <= l.q_upper && s.v >= -l.v_max && s.v <= l.v_max && s.tau_ff >= -l.tau_max &&
            s.tau_ff <= l.tau_max))
        __builtin_trap();
    }
    g_bridge->outbox().clear();
    Event e;
    while (g_bridge->events().pop(e)) {
    }
  }
  return 0;
}
