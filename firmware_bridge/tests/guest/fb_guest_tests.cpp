// Socket-level tests of the bridge on a real Linux CAN stack (vcan), run inside a Debian kernel in
// QEMU by tools/qemu_run.sh (or directly with --direct on a machine with AF_CAN).
//
// One process plays every role, each on its own raw socket per bus:
//   host thread     Bridge + HostLoop at 1 kHz (clock_nanosleep, CLOCK_MONOTONIC)
//   device threads  one per bus: the JointDrivers of that bus (tests/sim_devices.hpp), answering
//                   each setpoint with feedback and running their own watchdog every <= 1 ms
//   sniffer thread  counts every frame on every bus by kind (compared with can_budget's figures)
//
// Timing is judged by the guest's own CLOCK_MONOTONIC (and the kernel's frame time stamps); the
// bounds are the spec's, never scaled by the emulation slowdown, which is measured and printed.
#include <gtest/gtest.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <unistd.h>
#include <memory>
#include <thread>
#include <vector>

#include "firmware_bridge/bridge.hpp"
#include "firmware_bridge/bus_budget.hpp"
#include "firmware_bridge/loop.hpp"
#include "firmware_bridge/realtime.hpp"
#include "firmware_bridge/transport.hpp"
#include "firmware_bridge/vcan_setup.hpp"
#include "../sim_devices.hpp"

using namespace fb;

namespace {

struct Options {
  std::string config = "talos_can.yaml";
  std::string limits = "talos_limits.yaml";
  bool create_vcan = false;
  int cycles = 10000;
  int64_t host_calibration_ns = 0;
  bool realtime = true;
  bool kvaser = false;
} g_opt;

int64_t g_guest_calibration_ns = 0;

uint64_t mono_us() { return uint64_t(monotonic_ns() / 1000); }

// Fixed CPU workload (encode/decode of every TALOS joint's frames); min of 5 runs. Counts the
// decoded positions more than half a quantisation step off the encoded ones into round_trip_errors.
int64_t calibration_ns(const BridgeModel& m, int& round_trip_errors) {
  int64_t best = INT64_MAX;
  round_trip_errors = 0;
  volatile float sink = 0;
  for (int rep = 0; rep < 5; ++rep) {
    const int64_t t0 = monotonic_ns();
    float acc = 0;
    for (int i = 0; i < 3000; ++i)
      for (int j = 0; j < m.n_joints; ++j) {
        const JointRanges& r = m.joints[size_t(j)].ranges;
        uint8_t buf[8];
        // Across the joint's limits (decoding clamps to them).
        const float q = r.limits.q_lower + 0.01f * float(i % 100) * (r.limits.q_upper - r.limits.q_lower);
        encode_setpoint_slot(r, Setpoint{q, 0.1f, 1.f, 10.f, 1.f}, uint8_t(i), buf);
        const float q_decoded = decode_setpoint_slot(r, buf, nullptr, nullptr).q;
        if (!(std::abs(q_decoded - q) <= 0.5f * r.q.step() + 2e-6f)) ++round_trip_errors;  // + float rounding
        acc += q_decoded + std::sin(acc);
      }
    sink = acc;
    best = std::min(best, monotonic_ns() - t0);
  }
  (void)sink;
  return best;
}

BridgeConfig load_with_limits(const std::string& path) {
  BridgeConfig cfg = load_config(path);
  apply_limits(cfg, read_limits_yaml(g_opt.limits), g_opt.limits);
  return cfg;
}
const BridgeConfig& config() {
  static const BridgeConfig c = load_with_limits(g_opt.config);
  return c;
}
const BridgeModel& model() {
  static const BridgeModel m = BridgeModel::from_config(config());
  return m;
}

enum Kind { kSetpointK, kFeedbackK, kHeartbeatK, kCommandK, kEStopK, kFaultK, kOtherK, kKinds };
Kind kind_of(uint32_t id) {
  if (id == can_id::kEStop) return kEStopK;
  if (id == can_id::kHeartbeat) return kHeartbeatK;
  if ((id >= can_id::kSetpointGroup && id < can_id::kSetpointGroup + kMaxGroups) ||
      (id > can_id::kSetpoint && id <= can_id::kSetpoint + kMaxNodeId))
    return kSetpointK;
  if (id > can_id::kFeedback && id <= can_id::kFeedback + kMaxNodeId) return kFeedbackK;
  if (id >= can_id::kCommand && id <= can_id::kCommand + kMaxNodeId) return kCommandK;
  if (id > can_id::kFault && id <= can_id::kFault + kMaxNodeId) return kFaultK;
  return kOtherK;
}

// Everything of one test run: sockets, threads, recordings.
struct Rig {
  const BridgeConfig& cfg;
  const BridgeModel& m;
  std::vector<JointLimits> lims;
  std::unique_ptr<SyntheticTrajectory> traj;
  std::unique_ptr<Bridge> br;
  SocketCanTransport host_tr, dev_tr, sniff_tr;
  std::array<test::SimBus, kMaxBuses> buses;
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  std::array<std::array<std::atomic<uint64_t>, kKinds>, kMaxBuses> counts{};
  // Recordings (cycles x joints) from start_recording(): the k-th setpoint the host sent and the
  // k-th each driver decoded, with their sequence numbers.
  int cycles_cap = 0;
  std::vector<Setpoint> sent, got;
  std::vector<uint16_t> sent_seq, got_seq;
  std::array<int, kMaxJoints> got_n{};
  uint64_t rec_cycle0 = 0;
  std::array<std::array<uint64_t, kKinds>, kMaxBuses> counts0{};
  std::atomic<bool> recording{false};
  // e-stop: time each driver entered kEStop (device monotonic us) and kernel stamp of the frame.
  std::array<std::atomic<int64_t>, kMaxJoints> estop_seen_us{};
  std::array<std::atomic<int64_t>, kMaxBuses> estop_kstamp_ns{};  // SO_TIMESTAMPNS (CLOCK_REALTIME)

  // Host, device and sniffer sockets on the config's interfaces unless dev_ifs names others (two
  // controllers on one emulated bus: host on one, drivers and sniffer on the other).
  explicit Rig(int cycles, const BridgeConfig& c = config(), const BridgeModel& mm = model(),
               std::vector<std::string> dev_ifs = {})
      : cfg(c), m(mm), cycles_cap(cycles) {
    lims = m.joint_limits();
    traj = std::make_unique<SyntheticTrajectory>(lims, SyntheticTrajectory::Options{});
    br = std::make_unique<Bridge>(m, *traj);
    sent.resize(size_t(cycles + 2) * size_t(m.n_joints));
    got.resize(sent.size());
    sent_seq.resize(size_t(cycles + 2));
    got_seq.resize(sent.size());
    std::vector<std::string> ifs;
    std::vector<BusMode> modes;
    for (int b = 0; b < m.n_buses; ++b) {
      ifs.push_back(cfg.buses[size_t(b)].interface);
      modes.push_back(m.buses[size_t(b)].mode);
      buses[size_t(b)].init(m, b);
    }
    for (auto [tr, role] : {std::pair{&host_tr, SocketRole::kHost}, std::pair{&dev_tr, SocketRole::kDevice},
                             std::pair{&sniff_tr, SocketRole::kSniffer}}) {
      const std::string err = tr->open(tr == &host_tr || dev_ifs.empty() ? ifs : dev_ifs, modes, role);
      if (!err.empty()) {
        ADD_FAILURE() << "cannot open " << err;
        throw std::runtime_error(err);
      }
    }
    for (int b = 0; b < m.n_buses; ++b) {
      const int big = 8 << 20;
      setsockopt(sniff_tr.fd(b), SOL_SOCKET, SO_RCVBUFFORCE, &big, sizeof big);
      setsockopt(dev_tr.fd(b), SOL_SOCKET, SO_RCVBUFFORCE, &big, sizeof big);
      setsockopt(host_tr.fd(b), SOL_SOCKET, SO_RCVBUFFORCE, &big, sizeof big);
    }
    for (auto& e : estop_seen_us) e = -1;
    for (auto& e : estop_kstamp_ns) e = -1;
    for (int b = 0; b < m.n_buses; ++b) threads.emplace_back([this, b] { device_loop(b); });
    threads.emplace_back([this] { sniffer_loop(); });
  }
  ~Rig() { join(); }
  void join() {
    stop = true;
    for (auto& t : threads)
      if (t.joinable()) t.join();
  }

  void device_loop(int b) {
    test::SimBus& sim = buses[size_t(b)];
    pollfd p{dev_tr.fd(b), POLLIN, 0};
    auto emit = [&](const CanFrame& f) { dev_tr.send(b, f); };
    while (!stop.load(std::memory_order_relaxed)) {
      poll(&p, 1, 1);
      CanFrame f;
      int64_t t;
      BusError e;
      while (dev_tr.receive(b, f, t, e) == 1) {
        const uint64_t now = mono_us();
        const bool is_estop = f.id == can_id::kEStop;
        if (is_estop && estop_kstamp_ns[size_t(b)] < 0) estop_kstamp_ns[size_t(b)] = dev_tr.kernel_stamp_ns(b);
        sim.on_host_frame(f, now, 1e-3f, emit, [&](const test::SimBus::Node& nd) {
          if (!recording.load(std::memory_order_relaxed)) return;
          const int idx = got_n[size_t(nd.joint)]++;
          if (idx > cycles_cap + 1) return;
          const size_t k = size_t(idx) * size_t(m.n_joints) + size_t(nd.joint);
          got[k] = nd.drv.setpoint();
          got_seq[k] = nd.drv.last_seq();
        });
        if (is_estop)
          for (int i = 0; i < sim.n; ++i) {
            const auto& nd = sim.nodes[size_t(sim.ids[size_t(i)])];
            if (nd.drv.state() == DriverState::kEStop && estop_seen_us[size_t(nd.joint)] < 0)
              estop_seen_us[size_t(nd.joint)] = int64_t(nd.drv.state_change_us());
          }
      }
      sim.tick(mono_us(), emit);
    }
  }

  void sniffer_loop() {
    std::vector<pollfd> p;
    for (int b = 0; b < m.n_buses; ++b) p.push_back({sniff_tr.fd(b), POLLIN, 0});
    while (!stop.load(std::memory_order_relaxed)) {
      poll(p.data(), p.size(), 2);
      for (int b = 0; b < m.n_buses; ++b) {
        CanFrame f;
        int64_t t;
        BusError e;
        int rc;
        while ((rc = sniff_tr.receive(b, f, t, e)) != 0 && rc != -EAGAIN) {
          if (rc == 1) counts[size_t(b)][size_t(kind_of(f.id))]++;
          if (rc < 0) break;
        }
      }
    }
  }

  // Runs the host loop; hook(i, now) before each cycle. Records the setpoints sent per sequence.
  template <class Hook>
  HostLoop run(int n, Hook&& hook) {
    HostLoop loop(*br, host_tr, size_t(n) + 1);
    loop.run(uint64_t(n), [&](uint64_t i, int64_t now) {
      record_sent();
      return hook(i, now);
    });
    record_sent();
    return loop;
  }
  void record_sent() {
    if (!recording) return;
    const int64_t idx = int64_t(br->cycles() - rec_cycle0) - 1;
    if (idx < 0 || idx > cycles_cap + 1) return;
    sent_seq[size_t(idx)] = br->seq();
    for (int j = 0; j < m.n_joints; ++j) sent[size_t(idx) * size_t(m.n_joints) + size_t(j)] = br->sent(j);
  }
  void start_recording() {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // earlier frames are processed
    for (int b = 0; b < m.n_buses; ++b)
      for (int k = 0; k < kKinds; ++k) counts0[size_t(b)][size_t(k)] = count(b, Kind(k));
    rec_cycle0 = br->cycles();
    recording = true;
  }
  // Runs a few cycles until every joint has answered, then enables. Returns false if refused.
  bool warm_up_and_enable() {
    HostLoop loop(*br, host_tr, 64);
    loop.run(20, [](uint64_t, int64_t) { return true; });
    loop.drain();
    const bool ok = br->request_enable(monotonic_ns());
    Event e;
    while (br->events().pop(e))
      if (e.cause == cause::kEnableRefused) std::printf("enable refused: causes 0x%x joint %d\n", e.detail, e.joint);
    return ok;
  }
  uint64_t count(int b, Kind k) const { return counts[size_t(b)][size_t(k)].load(); }
  test::SimBus::Node& node_of(int j) {
    const JointModel& jm = m.joints[size_t(j)];
    return buses[size_t(jm.bus)].nodes[size_t(jm.node_id)];
  }
};

void print_timing(const char* what, const HostLoop& loop, int64_t period) {
  const TimingSummary per = summarize_abs(loop.period_ns(), period, loop.samples());
  const TimingSummary late = summarize_abs(loop.lateness_ns(), 0, loop.samples());
  std::printf("%s: %zu cycles, |period - 1 ms| median %.1f us p99 %.1f us max %.1f us; wake-up lateness median %.1f us "
              "p99 %.1f us max %.1f us; overruns %llu\n",
              what, per.n, per.median_us, per.p99_us, per.max_us, late.median_us, late.p99_us, late.max_us,
              (unsigned long long)loop.overruns());
}

}  // namespace

TEST(Guest, Slowdown) {
  int round_trip_errors = 0;
  g_guest_calibration_ns = calibration_ns(model(), round_trip_errors);
  std::printf("GUEST_CALIBRATION_NS=%lld\n", (long long)g_guest_calibration_ns);
  if (g_opt.host_calibration_ns > 0)
    std::printf("GUEST_SLOWDOWN=%.2f (guest %.3f ms / host %.3f ms for the same encode/decode workload)\n",
                double(g_guest_calibration_ns) / double(g_opt.host_calibration_ns), g_guest_calibration_ns * 1e-6,
                g_opt.host_calibration_ns * 1e-6);
  EXPECT_EQ(round_trip_errors, 0) << "the guest's setpoint encode/decode round trip";
}

// Streams n cycles after enabling and checks order, quantisation and frame counts against the
// budget of r.cfg.
void stream_and_check(Rig& r, int n) {
  ASSERT_TRUE(r.warm_up_and_enable());
  r.start_recording();
  const int64_t t0 = monotonic_ns();
  HostLoop loop = r.run(n, [](uint64_t, int64_t) { return true; });
  const int64_t t1 = monotonic_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // last answers drain
  r.recording = false;
  r.join();
  const uint64_t cycles = r.br->cycles() - r.rec_cycle0;
  ASSERT_EQ(cycles, uint64_t(n));
  EXPECT_EQ(r.br->state(), BridgeState::kActive) << "watchdog tripped during streaming";
  print_timing("guest 1 kHz loop", loop, r.m.period_ns);
  const double elapsed = double(t1 - t0) * 1e-9;
  std::printf("streamed %d cycles in %.3f s guest time (%.1f cycles/s)\n", n, elapsed, n / elapsed);

  // Every cycle's setpoint of every joint decoded once, in order, within quantisation of what was sent.
  size_t bad = 0, out_of_order = 0, missing = 0;
  for (int j = 0; j < r.m.n_joints; ++j) {
    const JointRanges& q = r.m.joints[size_t(j)].ranges;
    const uint16_t mask = r.m.buses[size_t(r.m.joints[size_t(j)].bus)].mode == BusMode::kFd ? 0xFFFF : 0xF;
    EXPECT_EQ(r.node_of(j).drv.counters().seq_gaps, 0u) << "joint " << j;
    EXPECT_EQ(r.got_n[size_t(j)], n) << "joint " << j << ": setpoints decoded";
    missing += size_t(std::max(0, n - r.got_n[size_t(j)]));
    for (int i = 0; i < std::min(n, r.got_n[size_t(j)]); ++i) {
      const size_t k = size_t(i) * size_t(r.m.n_joints) + size_t(j);
      if ((r.got_seq[k] & mask) != (r.sent_seq[size_t(i)] & mask)) ++out_of_order;
      const Setpoint& s = r.sent[k];
      const Setpoint& d = r.got[k];
      auto off = [](float a, float b, const FixedRange& fr) { return std::fabs(a - b) > 0.5f * fr.step() + 1e-5f * (1 + std::fabs(a)); };
      if (off(s.q, d.q, q.q) || off(s.v, d.v, q.v) || off(s.tau_ff, d.tau_ff, q.tau) || off(s.kp, d.kp, q.kp) ||
          off(s.kd, d.kd, q.kd))
        ++bad;
    }
  }
  uint64_t late = 0, lost = 0;
  for (int j = 0; j < r.m.n_joints; ++j) {
    late += r.br->joint_stats(j).late;
    lost += r.br->joint_stats(j).lost_events;
  }
  std::printf("feedback: %llu late answers (previous cycle's feedback not yet in at a cycle start) over %d x %d, "
              "%llu losses\n", (unsigned long long)late, n, r.m.n_joints, (unsigned long long)lost);
  EXPECT_EQ(lost, 0u);
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(bad, 0u);
  std::printf("setpoints: %d cycles x %d joints, missing %zu, out of order %zu, outside quantisation %zu\n", n,
              r.m.n_joints, missing, out_of_order, bad);

  // Frame counts per bus against the budget tool's per-cycle and per-second figures.
  const std::vector<BusBudget> budget = compute_budget(r.cfg);
  for (int b = 0; b < r.m.n_buses; ++b) {
    const BusBudget& bb = budget[size_t(b)];
    const BusConfig& bc = r.cfg.buses[size_t(b)];
    const uint64_t sp = r.count(b, kSetpointK) - r.counts0[size_t(b)][kSetpointK];
    const uint64_t fbk = r.count(b, kFeedbackK) - r.counts0[size_t(b)][kFeedbackK];
    const uint64_t hb = r.count(b, kHeartbeatK) - r.counts0[size_t(b)][kHeartbeatK];
    EXPECT_EQ(sp, uint64_t(n) * uint64_t(bb.setpoint_frames_per_cycle)) << bb.interface;
    EXPECT_EQ(fbk, uint64_t(n) * uint64_t(bb.feedback_frames_per_cycle)) << bb.interface;
    // Heartbeats are time-driven: one per heartbeat period of the guest clock (>= the budget's
    // per-cycle share, more if the loop ran slower than 1 kHz).
    const double hb_expected = elapsed * r.cfg.heartbeat_hz;
    EXPECT_GE(double(hb), std::floor(n * r.cfg.heartbeat_hz / r.cfg.rate_hz) - 1) << bb.interface;
    EXPECT_LE(double(hb), hb_expected + 2) << bb.interface;
    double wire = double(fbk) * frame_time_s(bc.mode, 8, bc.nominal_bitrate, bc.data_bitrate) +
                  double(hb) * frame_time_s(bc.mode, 2, bc.nominal_bitrate, bc.data_bitrate);
    for (int len : setpoint_frame_lengths(r.cfg, b))
      wire += double(n) * frame_time_s(bc.mode, len, bc.nominal_bitrate, bc.data_bitrate);
    std::printf("bus %s: setpoint %llu (budget %llu), feedback %llu (budget %llu), heartbeat %llu (budget %.0f at "
                "%.0f Hz); wire load of the counted frames over the guest time %.1f%% (budget %.1f%% at 1 kHz)\n",
                bb.interface.c_str(), (unsigned long long)sp, (unsigned long long)(uint64_t(n) * bb.setpoint_frames_per_cycle),
                (unsigned long long)fbk, (unsigned long long)(uint64_t(n) * bb.feedback_frames_per_cycle),
                (unsigned long long)hb, hb_expected, r.cfg.heartbeat_hz, 100 * wire / elapsed, 100 * bb.load);
    EXPECT_EQ(r.br->bus_stats(b).tx_errors, 0u);
    EXPECT_EQ(r.count(b, kOtherK), 0u);
  }
}

TEST(Guest, StreamsSetpointsInOrderWithinQuantisationAndFrameCountsMatchBudget) {
  Rig r(g_opt.cycles);
  stream_and_check(r, g_opt.cycles);
}

TEST(Guest, EStopReachesEveryJointWithin2ms) {
  Rig r(1);
  ASSERT_TRUE(r.warm_up_and_enable());
  int64_t t_req = 0, t_req_rt = 0;
  r.run(200, [&](uint64_t i, int64_t) {
    if (i == 100) {
      timespec rt;
      clock_gettime(CLOCK_REALTIME, &rt);
      t_req = monotonic_ns();
      t_req_rt = int64_t(rt.tv_sec) * 1'000'000'000 + rt.tv_nsec;
      r.br->request_estop(t_req);  // queued now, sent by this iteration's flush
    }
    return true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  r.join();
  int64_t worst = 0;
  for (int j = 0; j < r.m.n_joints; ++j) {
    ASSERT_GE(r.estop_seen_us[size_t(j)].load(), 0) << "joint " << j << " never saw the e-stop";
    const int64_t lat_us = r.estop_seen_us[size_t(j)] - t_req / 1000;
    EXPECT_GE(lat_us, 0) << j;
    EXPECT_LE(lat_us, 2000) << "joint " << j;
    worst = std::max(worst, lat_us);
    EXPECT_EQ(r.node_of(j).drv.state(), DriverState::kEStop) << j;
  }
  std::printf("e-stop: request -> last of %d drivers in e-stop: %lld us (guest clock; bound 2000 us)\n", r.m.n_joints,
              (long long)worst);
  // Cross-check with the kernel's receive time stamps of the e-stop frame on each driver socket
  // (another clock, CLOCK_REALTIME, taken by the CAN stack): each lies after the request and
  // within the bound.
  for (int b = 0; b < r.m.n_buses; ++b) {
    const int64_t k = r.estop_kstamp_ns[size_t(b)].load();
    ASSERT_GT(k, 0) << "bus " << b << ": no kernel time stamp";
    const int64_t lat_us = (k - t_req_rt) / 1000;
    EXPECT_GE(k - t_req_rt, 0) << "bus " << b;
    EXPECT_LE(lat_us, 2000) << "bus " << b;
    std::printf("e-stop: kernel receive stamp on %s: %lld us after the request\n", r.cfg.buses[size_t(b)].interface.c_str(),
                (long long)lat_us);
  }
  EXPECT_EQ(r.br->state(), BridgeState::kEStop);
  for (int b = 0; b < r.m.n_buses; ++b) EXPECT_EQ(r.count(b, kEStopK), uint64_t(r.m.estop_repeats));
}

TEST(Guest, DeviceWatchdogTripsWithinItsTimeoutWhenTheHostStops) {
  Rig r(1);
  ASSERT_TRUE(r.warm_up_and_enable());
  r.run(100, [](uint64_t, int64_t) { return true; });
  const int64_t host_stopped = monotonic_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  r.join();
  const int64_t timeout_us = int64_t(r.m.device_timeout_us);
  int64_t worst = 0, earliest = INT64_MAX;
  for (int j = 0; j < r.m.n_joints; ++j) {
    const JointDriver& d = r.node_of(j).drv;
    ASSERT_EQ(d.state(), DriverState::kDamping) << "joint " << j;
    const int64_t after = int64_t(d.state_change_us()) - int64_t(d.last_host_rx_us());
    EXPECT_GT(after, timeout_us) << "tripped early, joint " << j;
    EXPECT_LE(after, timeout_us + 2000) << "joint " << j << " (timeout + two device ticks)";
    EXPECT_GE(int64_t(d.state_change_us()), host_stopped / 1000 + timeout_us - 1000) << j;
    worst = std::max(worst, after);
    earliest = std::min(earliest, after);
  }
  std::printf("device watchdog: last host frame -> damping %lld..%lld us over %d drivers (timeout %lld us)\n",
              (long long)earliest, (long long)worst, r.m.n_joints, (long long)timeout_us);
  for (int b = 0; b < r.m.n_buses; ++b) EXPECT_EQ(r.count(b, kFaultK), uint64_t(r.m.buses[size_t(b)].n_joints));
}

TEST(Guest, SilentJointIsDetectedAndReported) {
  Rig r(1);
  ASSERT_TRUE(r.warm_up_and_enable());
  const int victim = r.cfg.joint_index("leg_left_4_joint");
  int64_t muted_at = 0;
  r.run(100, [&](uint64_t i, int64_t now) {
    if (i == 30) {
      muted_at = now;
      r.node_of(victim).mute = true;
    }
    return true;
  });
  r.join();
  EXPECT_EQ(r.br->state(), BridgeState::kSafe);
  Event e;
  bool found = false;
  while (r.br->events().pop(e))
    if (e.cause == cause::kFeedbackLost) {
      found = true;
      break;
    }
  ASSERT_TRUE(found);
  EXPECT_EQ(e.joint, victim);
  EXPECT_EQ(e.to, BridgeState::kSafe);
  const int64_t dt = e.t_ns - muted_at;
  std::printf("silent joint %s detected after %.2f ms (feedback timeout %.1f ms), bridge -> %s\n",
              r.cfg.joints[size_t(victim)].name.c_str(), dt * 1e-6, r.m.feedback_timeout_ns * 1e-6, state_name(e.to));
  EXPECT_GT(dt, r.m.feedback_timeout_ns - r.m.period_ns);
  EXPECT_LE(dt, r.m.feedback_timeout_ns + 3 * r.m.period_ns);
  for (int j = 0; j < r.m.n_joints; ++j)
    if (j != victim) {
      EXPECT_EQ(r.br->joint_stats(j).lost_events, 0u) << j;
    }
}

TEST(Guest, BusOffErrorFrameTripsTheHostWatchdog) {
  Rig r(1);
  ASSERT_TRUE(r.warm_up_and_enable());
  // An error frame as a controller driver would report bus-off, injected on can3.
  SocketCanTransport inj;
  ASSERT_EQ(inj.open({r.cfg.buses[3].interface}, {BusMode::kFd}, SocketRole::kSniffer), "");
  r.run(60, [&](uint64_t i, int64_t) {
    if (i == 30) {
      alignas(8) unsigned char raw[16] = {};
      const uint32_t id = 0x20000000u | 0x40u;  // CAN_ERR_FLAG | CAN_ERR_BUSOFF
      std::memcpy(raw, &id, 4);
      raw[4] = 8;
      EXPECT_EQ(::write(inj.fd(0), raw, 16), 16);
    }
    return true;
  });
  r.join();
  EXPECT_EQ(r.br->state(), BridgeState::kSafe);
  Event e;
  bool found = false;
  while (r.br->events().pop(e)) found |= (e.cause == cause::kBusOff && e.bus == 3);
  EXPECT_TRUE(found);
}

TEST(Guest, CycleCostAndLoopJitterOnVcan) {
  // The 1 kHz loop with all 32 drivers answering on vcan, once with the host thread SCHED_FIFO (as
  // the whole process runs when the OS grants it) and once SCHED_OTHER. Reported, not asserted
  // beyond completion: under -icount the guest clock counts instructions (1 ns each).
  for (int rt : {1, 0}) {
    int pol0 = 0, pol = 0;
    sched_param p0{}, cur{};
    pthread_getschedparam(pthread_self(), &pol0, &p0);
    if (rt == 0) {
      sched_param z{};
      pthread_setschedparam(pthread_self(), SCHED_OTHER, &z);  // threads of this run inherit it
    }
    pthread_getschedparam(pthread_self(), &pol, &cur);
    Rig r(1);
    ASSERT_TRUE(r.warm_up_and_enable());
    const int n = 2000;
    HostLoop loop = r.run(n, [](uint64_t, int64_t) { return true; });
    r.join();
    EXPECT_EQ(loop.samples(), size_t(n));
    EXPECT_EQ(r.br->state(), BridgeState::kActive);
    const TimingSummary cost = summarize_abs(loop.cost_ns(), 0, loop.samples());
    char what[96];
    std::snprintf(what, sizeof what, "guest loop on vcan, host thread %s", pol == SCHED_FIFO ? "SCHED_FIFO 80" : "SCHED_OTHER");
    print_timing(what, loop, r.m.period_ns);
    std::printf("%s: cycle cost (drain 32 feedback + cycle + send 5-6 frames) median %.1f us p99 %.1f us max %.1f us\n",
                what, cost.median_us, cost.p99_us, cost.max_us);
    pthread_setschedparam(pthread_self(), pol0, &p0);
  }
}

TEST(Kvaser, ClassicCanOverTwoEmulatedSja1000Controllers) {
  // Host on can0, drivers and sniffer on can1: two SJA1000 controllers (kvaser_pci driver) on one
  // QEMU CAN bus, classic frames, bit rate set and state read through libsocketcan.
  ASSERT_TRUE(g_opt.kvaser) << "needs the emulated controllers: qemu_run.sh --kvaser 2 ... --kvaser";
  static const BridgeConfig cfg = load_with_limits("test_classic_kvaser.yaml");
  static const BridgeModel m = BridgeModel::from_config(cfg);
  for (const char* ifc : {"can0", "can1"}) {
    EXPECT_EQ(controller_state(ifc), "ERROR-ACTIVE") << ifc;
    std::printf("%s: %s\n", ifc, controller_state(ifc).c_str());
  }
  Rig r(2000, cfg, m, {"can1"});
  stream_and_check(r, 2000);
}

int main(int argc, char** argv) {
  CLI::App app{"firmware_bridge socket-level tests on vcan (run in QEMU by qemu_run.sh, or directly)"};
  bool calibrate = false;
  app.add_option("--config", g_opt.config, "bus config YAML")->capture_default_str();
  app.add_option("--limits", g_opt.limits, "joint limits YAML written by fb_export_limits")->capture_default_str();
  app.add_flag("--create-vcan", g_opt.create_vcan, "create the config's interfaces as vcan (needs CAP_NET_ADMIN)");
  app.add_option("--cycles", g_opt.cycles, "setpoint cycles of the streaming test")->capture_default_str();
  app.add_option("--host-calibration-ns", g_opt.host_calibration_ns, "host time of the calibration workload");
  app.add_flag("--kvaser", g_opt.kvaser, "configure can0/can1 (emulated SJA1000) to 1 Mbit/s with libsocketcan for Kvaser.*");
  app.add_flag("--calibrate", calibrate, "print the calibration workload time (CALIBRATION_NS=) and exit");
  app.allow_extras();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::vector<std::string> rest = app.remaining();
  std::vector<char*> gargv{argv[0]};
  for (auto& s : rest) gargv.push_back(s.data());
  int gargc = int(gargv.size());
  try {
    if (calibrate) {
      int round_trip_errors = 0;
      std::printf("CALIBRATION_NS=%lld\n", (long long)calibration_ns(model(), round_trip_errors));
      if (round_trip_errors == 0) return 0;
      std::fprintf(stderr, "fb_guest_tests: %d setpoint positions decoded more than half a step off\n", round_trip_errors);
      return 1;
    }
    if (g_opt.kvaser)
      for (const char* ifc : {"can0", "can1"})
        if (const std::string err = configure_controller(ifc, 1000000); !err.empty()) {
          std::fprintf(stderr, "fb_guest_tests: %s\n", err.c_str());
          return 3;
        }
    if (g_opt.create_vcan)
      for (const BusConfig& b : config().buses) {
        const std::string err = create_vcan(b.interface);
        if (!err.empty()) {
          std::fprintf(stderr, "fb_guest_tests: %s\n", err.c_str());
          return 3;
        }
      }
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "fb_guest_tests: %s\n", e.what());
    return 3;
  }
  apply_realtime(RtOptions{g_opt.realtime, 80, -1}, "fb_guest_tests");
  ::testing::InitGoogleTest(&gargc, gargv.data());
  return RUN_ALL_TESTS();
}
