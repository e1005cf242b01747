#pragma once
#include "firmware_bridge/bridge_model.hpp"
#include "firmware_bridge/bus_config.hpp"

namespace fb::test {
// The shipped TALOS config with limits from the URDF (paths compiled in by CMake).
inline const BridgeConfig& talos_config() {
  static const BridgeConfig cfg = load_config(FB_CONFIG, TALOS_URDF);
  return cfg;
}
inline const BridgeModel& talos_model() {
  static const BridgeModel m = BridgeModel::from_config(talos_config());
  return m;
}
}  // namespace fb::test
