// Command-line plumbing shared by the bridge tools: the --config / --urdf options and loading the
// bus map with the URDF's joint limits, reporting a bad file as "<program>: <reason>".
#pragma once
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <string>

#include "firmware_bridge/bridge_model.hpp"
#include "firmware_bridge/bus_config.hpp"

namespace fb {

struct BridgeFiles {
  std::string config_path, urdf = TALOS_URDF_DEFAULT;
  void add_options(CLI::App& app) {
    app.add_option("-c,--config", config_path, "bus config YAML")->required();
    app.add_option("--urdf", urdf, "URDF with the joint limits")->capture_default_str();
  }
  // Fills cfg and m; false (after printing why) on a bad config or URDF.
  bool load(const char* program, BridgeConfig& cfg, BridgeModel& m) const {
    try {
      cfg = load_config(config_path, urdf);
      m = BridgeModel::from_config(cfg);
      return true;
    } catch (const ConfigError& e) {
      fmt::print(stderr, "{}: {}\n", program, e.what());
      return false;
    }
  }
};

}  // namespace fb
