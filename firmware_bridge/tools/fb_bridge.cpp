// fb_bridge: runs the host side on the configured SocketCAN interfaces at the configured rate,
// with the synthetic setpoint trajectory until the runtime's PlanPolicy is wired in. Prints every
// safety event as it happens and per-joint statistics at the end. Ctrl-C disables and stops;
// SIGUSR1 requests an emergency stop, SIGUSR2 an enable (operator hooks, e.g. `kill -USR1 <pid>`).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <thread>

#include "firmware_bridge/bridge.hpp"
#include "firmware_bridge/loop.hpp"
#include "firmware_bridge/realtime.hpp"
#include "firmware_bridge/transport.hpp"
#include "bridge_cli.hpp"

using namespace fb;

namespace {
std::atomic<bool> g_stop{false}, g_estop{false}, g_enable{false};
void on_signal(int sig) {
  if (sig == SIGUSR1) g_estop = true;
  else if (sig == SIGUSR2) g_enable = true;
  else g_stop = true;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"firmware_bridge host: 1 kHz setpoints to the joint drivers over SocketCAN"};
  BridgeFiles files;
  double duration = 10, amplitude = 0.1;
  bool enable = false, no_rt = false;
  int cpu = 0, prio = 80;
  files.add_options(app);
  app.add_option("-d,--duration", duration, "seconds to run")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_flag("--enable", enable, "enable the drivers once every joint answers (otherwise stay disabled)");
  app.add_option("--amplitude", amplitude, "synthetic trajectory amplitude, fraction of each joint's half range")
      ->capture_default_str();
  app.add_flag("--no-rt", no_rt, "do not ask for SCHED_FIFO / mlockall / pinning");
  app.add_option("--cpu", cpu, "CPU to pin the loop to (-1: none)")->capture_default_str();
  app.add_option("--priority", prio, "SCHED_FIFO priority")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  BridgeConfig cfg;
  BridgeModel m;
  if (!files.load("fb_bridge", cfg, m)) return 1;
  std::vector<std::string> ifs;
  std::vector<BusMode> modes;
  for (const BusConfig& b : cfg.buses) {
    ifs.push_back(b.interface);
    modes.push_back(b.mode);
    fmt::print("fb_bridge: {} controller: {}\n", b.interface, controller_state(b.interface));
  }
  SocketCanTransport tr;
  if (const std::string err = tr.open(ifs, modes, SocketRole::kHost); !err.empty()) {
    fmt::print(stderr, "fb_bridge: cannot open {}\n", err);
    return 1;
  }
  std::vector<JointLimits> lims = m.joint_limits();
  SyntheticTrajectory::Options opt;
  opt.amplitude = float(amplitude);
  SyntheticTrajectory traj(lims, opt);
  Bridge br(m, traj);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGUSR1, on_signal);
  std::signal(SIGUSR2, on_signal);

  std::atomic<bool> log_stop{false};
  std::thread logger([&] {  // non-real-time consumer of the event ring
    Event e;
    while (!log_stop) {
      while (br.events().pop(e))
        fmt::print("event t={:.6f} s {} -> {} cause {} joint {} bus {} detail 0x{:x}\n", e.t_ns * 1e-9,
                   state_name(e.from), state_name(e.to), cause_name(e.cause),
                   e.joint >= 0 ? cfg.joints[size_t(e.joint)].name : "-",
                   e.bus >= 0 ? cfg.buses[size_t(e.bus)].interface : "-", e.detail);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  apply_realtime(RtOptions{!no_rt, prio, cpu}, "fb_bridge");
  const uint64_t cycles = uint64_t(duration * cfg.rate_hz);
  HostLoop loop(br, tr, size_t(cycles));
  const uint64_t retry = uint64_t(0.1 * cfg.rate_hz);
  loop.run(cycles, [&](uint64_t i, int64_t now) {
    if (enable && br.state() == BridgeState::kDisabled && i >= 50 && i % retry == 0) br.request_enable(now);
    if (g_estop.exchange(false)) br.request_estop(now);  // sent by this cycle's flush
    if (g_enable.exchange(false)) br.request_enable(now);
    if (g_stop) return false;
    return true;
  });
  br.request_disable(monotonic_ns());
  br.cycle(monotonic_ns());
  loop.flush();
  log_stop = true;
  logger.join();

  const TimingSummary per = summarize_abs(loop.period_ns(), m.period_ns, loop.samples());
  fmt::print("fb_bridge: {} cycles, |period - nominal| median {:.1f} us p99 {:.1f} us max {:.1f} us, overruns {}\n",
             loop.samples(), per.median_us, per.p99_us, per.max_us, loop.overruns());
  for (int j = 0; j < m.n_joints; ++j) {
    const JointStats& s = br.joint_stats(j);
    fmt::print("  {:<22} feedback {:>8} late {:>6} lost {:>3} clamped {:>6} faults {:>3}\n", cfg.joints[size_t(j)].name,
               s.feedback, s.late, s.lost_events, s.clamped, s.faults);
  }
  for (int b = 0; b < m.n_buses; ++b) {
    const BusStats& s = br.bus_stats(b);
    fmt::print("  bus {:<6} rx {} tx {} tx_errors {} malformed {} unknown {} error_frames {}\n", cfg.buses[size_t(b)].interface,
               s.rx, s.tx, s.tx_errors, s.malformed, s.unknown, s.error_frames);
  }
  return 0;
}
