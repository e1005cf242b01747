// bench_bridge: cost of one 1 kHz cycle for all 32 TALOS joints, and the loop's period jitter, on
// the host without CAN (frames go to an in-memory sink). The same figures on vcan in the QEMU
// guest come from fb_guest_tests (Guest.CycleCostAndLoopJitterOnVcan).
//
//   build/bin/bench_bridge --benchmark_format=json
//
// Per-iteration times are kept so the counters give median and p99, not only the mean.
#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <memory>
#include <vector>

#include "firmware_bridge/bridge.hpp"
#include "firmware_bridge/loop.hpp"
#include "firmware_bridge/realtime.hpp"
#include "firmware_bridge/transport.hpp"

using namespace fb;

namespace {

std::string g_config = FB_CONFIG_DEFAULT, g_urdf = TALOS_URDF_DEFAULT;
int g_jitter_cycles = 3000;

const BridgeModel& model() {
  static const BridgeModel m = BridgeModel::from_config(load_config(g_config, g_urdf));
  return m;
}

struct Setup {
  std::vector<JointLimits> lims;
  std::unique_ptr<SyntheticTrajectory> traj;
  std::unique_ptr<Bridge> br;
  MemoryTransport tr{model().n_buses, 256};
  std::vector<CanFrame> fb_frames;  // one feedback frame per joint, replayed every cycle
  std::vector<int> fb_bus;
  Setup() {
    const BridgeModel& m = model();
    lims = m.joint_limits();
    traj = std::make_unique<SyntheticTrajectory>(lims, SyntheticTrajectory::Options{});
    br = std::make_unique<Bridge>(m, *traj);
    for (int j = 0; j < m.n_joints; ++j) {
      CanFrame f;
      f.id = can_id::kFeedback + uint32_t(m.joints[size_t(j)].node_id);
      f.len = 8;
      f.flags = kFlagFd | kFlagBrs;
      encode_feedback(m.joints[size_t(j)].ranges, Feedback{0.1f, 0.f, 1.f, 30.f, status::kEnabled, 0}, f.data);
      fb_frames.push_back(f);
      fb_bus.push_back(m.joints[size_t(j)].bus);
    }
  }
};

void percentiles(benchmark::State& st, std::vector<int64_t>& ns, size_t n) {
  if (n == 0) return;
  std::sort(ns.begin(), ns.begin() + long(n));
  st.counters["median_ns"] = double(ns[n / 2]);
  st.counters["p99_ns"] = double(ns[std::min(n - 1, size_t(0.99 * double(n)))]);
  st.counters["max_ns"] = double(ns[n - 1]);
}

// Policy + clamp + encode of all joints + send to the sink (the transmit half of a cycle).
void BM_EncodeSendCycle(benchmark::State& st) {
  Setup s;
  HostLoop loop(*s.br, s.tr, 1);
  std::vector<int64_t> ns(1 << 20);
  size_t n = 0;
  int64_t t = 1'000'000;
  for (auto _ : st) {
    const int64_t t0 = monotonic_ns();
    s.br->cycle(t);
    loop.flush();
    const int64_t t1 = monotonic_ns();
    if (n < ns.size()) ns[n++] = t1 - t0;
    t += 1'000'000;
  }
  percentiles(st, ns, n);
  st.counters["frames_per_cycle"] = double(s.tr.sent(0) + s.tr.sent(1) + s.tr.sent(2) + s.tr.sent(3) + s.tr.sent(4)) / double(st.iterations());
}
BENCHMARK(BM_EncodeSendCycle);

// Whole cycle: decode 32 feedback frames, watchdog, policy, encode, send.
void BM_FullCycle(benchmark::State& st) {
  Setup s;
  HostLoop loop(*s.br, s.tr, 1);
  std::vector<int64_t> ns(1 << 20);
  size_t n = 0;
  int64_t t = 1'000'000;
  for (auto _ : st) {
    for (size_t j = 0; j < s.fb_frames.size(); ++j) {
      s.fb_frames[j].data[7] = uint8_t(s.br->seq());
      s.tr.inject(s.fb_bus[j], s.fb_frames[j], t);
    }
    const int64_t t0 = monotonic_ns();
    loop.iterate(t);
    const int64_t t1 = monotonic_ns();
    if (n < ns.size()) ns[n++] = t1 - t0;
    t += 1'000'000;
  }
  percentiles(st, ns, n);
}
BENCHMARK(BM_FullCycle);

// The real 1 kHz loop (clock_nanosleep) with the full cycle, for g_jitter_cycles periods.
void BM_LoopJitter(benchmark::State& st) {
  const bool rt = st.range(0) != 0;
  int old_policy = 0;
  sched_param old_param{};
  pthread_getschedparam(pthread_self(), &old_policy, &old_param);
  bool granted = false;
  if (rt) {
    const RtStatus s = configure_sched_fifo(80);
    granted = s.ok;
    if (!s.ok) st.SetLabel("SCHED_FIFO refused: " + s.message);
    set_thread_affinity(1);
  }
  for (auto _ : st) {
    Setup s;
    HostLoop loop(*s.br, s.tr, size_t(g_jitter_cycles));
    int64_t dummy = 0;
    loop.run(uint64_t(g_jitter_cycles), [&](uint64_t, int64_t now) {
      for (size_t j = 0; j < s.fb_frames.size(); ++j) s.tr.inject(s.fb_bus[j], s.fb_frames[j], now);
      dummy += now;
      return true;
    });
    benchmark::DoNotOptimize(dummy);
    const TimingSummary per = summarize_abs(loop.period_ns(), model().period_ns, loop.samples());
    const TimingSummary late = summarize_abs(loop.lateness_ns(), 0, loop.samples());
    st.counters["period_dev_median_us"] = per.median_us;
    st.counters["period_dev_p99_us"] = per.p99_us;
    st.counters["period_dev_max_us"] = per.max_us;
    st.counters["wake_late_median_us"] = late.median_us;
    st.counters["wake_late_p99_us"] = late.p99_us;
    st.counters["wake_late_max_us"] = late.max_us;
    const TimingSummary cost = summarize_abs(loop.cost_ns(), 0, loop.samples());
    st.counters["cycle_cost_median_us"] = cost.median_us;
    st.counters["cycle_cost_p99_us"] = cost.p99_us;
    st.counters["overruns"] = double(loop.overruns());
    st.counters["cycles"] = double(loop.samples());
  }
  st.counters["sched_fifo"] = granted ? 1 : 0;
  pthread_setschedparam(pthread_self(), old_policy, &old_param);
}
BENCHMARK(BM_LoopJitter)->ArgName("rt")->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"firmware_bridge benchmarks (Google Benchmark; its --benchmark_* flags pass through)"};
  app.add_option("--config", g_config, "bus config YAML")->capture_default_str();
  app.add_option("--urdf", g_urdf, "URDF with the joint limits")->capture_default_str();
  app.add_option("--jitter-cycles", g_jitter_cycles, "1 kHz periods per BM_LoopJitter run")->capture_default_str();
  app.allow_extras();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    if (e.get_exit_code() == 0) std::printf("\nGoogle Benchmark flags: --benchmark_format=json, --benchmark_filter=<regex>, "
                                            "--benchmark_repetitions=<n>, --benchmark_min_time=<s> (plain number in 1.7)\n");
    return rc;
  }
  std::vector<std::string> rest = app.remaining();
  std::vector<char*> bargv{argv[0]};
  for (auto& s : rest) bargv.push_back(s.data());
  int bargc = int(bargv.size());
  try {
    model();
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "bench_bridge: %s\n", e.what());
    return 1;
  }
  benchmark::Initialize(&bargc, bargv.data());
  if (benchmark::ReportUnrecognizedArguments(bargc, bargv.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
