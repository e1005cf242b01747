// can_budget: prints the worst-case load of every bus of a bridge config (setpoints, feedback and
// heartbeats at the configured rates, bit stuffing included) and refuses a config over budget.
// Exit status: 0 within budget, 2 over budget, 1 bad config.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "firmware_bridge/bridge_model.hpp"
#include "firmware_bridge/bus_budget.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Bus load budget of a firmware_bridge CAN config (bit stuffing included)"};
  app.footer("Exit status: 0 every bus within the load ceiling, 2 a bus above it, 1 error.");
  std::string config_path;
  std::string urdf = TALOS_URDF_DEFAULT;
  double max_load = 0.70;
  app.add_option("config", config_path, "bus config YAML (e.g. firmware_bridge/config/talos_can.yaml)")->required();
  app.add_option("--urdf", urdf, "URDF whose revolute joints the config must map ('' = skip the check)")
      ->capture_default_str();
  app.add_option("--max-load", max_load, "refuse a bus above this fraction (also capped by the config's max_bus_load)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  bool ranges = false;
  app.add_flag("--ranges", ranges, "also print every joint's fixed-point ranges and resolutions (needs --urdf)");
  CLI11_PARSE(app, argc, argv);

  fb::BridgeConfig cfg;
  try {
    cfg = urdf.empty() ? fb::load_config(config_path) : fb::load_config(config_path, urdf);
  } catch (const fb::ConfigError& e) {
    fmt::print(stderr, "can_budget: {}\n", e.what());
    return 1;
  }
  const double ceiling = std::min(max_load, cfg.max_bus_load);
  if (ranges && !urdf.empty()) {
    const fb::BridgeModel m = fb::BridgeModel::from_config(cfg);
    fmt::print("joint ranges (setpoints are clamped to the URDF limits; the range adds the encoding margin):\n");
    fmt::print("| joint | bus/node | q range [rad] | q step | v range [rad/s] | v step | tau range [N m] | tau step | kp max / step | kd max / step |\n");
    fmt::print("|---|---|---|---|---|---|---|---|---|---|\n");
    for (int j = 0; j < m.n_joints; ++j) {
      const fb::JointRanges& r = m.joints[size_t(j)].ranges;
      fmt::print("| {} | {}/{} | [{:.4f}, {:.4f}] | {:.2e} | ±{:.3f} | {:.2e} | ±{:.2f} | {:.2e} | {:.0f} / {:.3f} | {:.0f} / {:.4f} |\n",
                 cfg.joints[size_t(j)].name, cfg.buses[size_t(m.joints[size_t(j)].bus)].interface,
                 m.joints[size_t(j)].node_id, r.q.lo, r.q.hi, r.q.step(), r.v.hi, r.v.step(), r.tau.hi, r.tau.step(),
                 r.kp.hi, r.kp.step(), r.kd.hi, r.kd.step());
    }
    fmt::print("\n");
  }
  fmt::print("config {}: {} joints on {} buses, {:.0f} Hz setpoints, {:.0f} Hz heartbeat, ceiling {:.1f}%\n",
             cfg.source, cfg.joints.size(), cfg.buses.size(), cfg.rate_hz, cfg.heartbeat_hz, 100 * ceiling);
  bool over = false;
  const auto budget = fb::compute_budget(cfg);
  for (size_t b = 0; b < budget.size(); ++b) {
    const fb::BusConfig& bus = cfg.buses[b];
    fmt::print("\nbus {} ({}): {}, {:.0f} kbit/s{}, {} joints\n", bus.interface, bus.name,
               bus.mode == fb::BusMode::kFd ? "CAN FD" : "classic CAN", bus.nominal_bitrate / 1e3,
               bus.mode == fb::BusMode::kFd ? fmt::format(" / {:.0f} kbit/s data", bus.data_bitrate / 1e3) : "",
               bus.joints.size());
    fmt::print("  {:<10} {:>8} {:>8} {:>10} {:>10} {:>8}\n", "frames", "per cyc", "bytes", "frames/s", "us/frame", "load");
    for (const fb::TrafficLine& l : budget[b].lines)
      fmt::print("  {:<10} {:>8} {:>8} {:>10.0f} {:>10.2f} {:>7.2f}%\n", l.kind, l.frames_per_cycle, l.payload,
                 l.frames_per_s, l.frame_us, 100 * l.load);
    const bool bad = budget[b].load > ceiling;
    over |= bad;
    fmt::print("  total load {:.2f}% {}\n", 100 * budget[b].load, bad ? "OVER BUDGET" : "ok");
  }
  if (over) {
    fmt::print(stderr, "can_budget: {} refused: a bus exceeds {:.1f}% load\n", cfg.source, 100 * ceiling);
    return 2;
  }
  fmt::print("\nwithin budget\n");
  return 0;
}
