// Bus configuration of the bridge: which joint is on which bus with which node ID, bus bit rates,
// loop rates, timeouts and safe-mode gains. Loaded once at start-up (may allocate and throw);
// the real-time parts only read the resulting immutable BridgeModel (see bridge_model.hpp).
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware_bridge/protocol.hpp"

namespace fb {

// Thrown on a bad config; what() names the file and the field.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct BusConfig {
  std::string name;
  std::string interface;           // SocketCAN interface, e.g. can0
  BusMode mode = BusMode::kFd;
  double nominal_bitrate = 1e6;    // bit/s, arbitration phase
  double data_bitrate = 5e6;       // bit/s, CAN FD data phase (BRS); ignored for classic
  std::vector<int> joints;         // indices into BridgeConfig::joints
};

struct JointConfig {
  std::string name;
  int bus = 0;                     // index into BridgeConfig::buses
  int node_id = 0;                 // 1..63, unique per bus
  JointLimits limits;              // URDF limits + configured gain ceilings
};

enum class SafeMode { kDamping, kHold };

struct BridgeConfig {
  std::string source;              // file the config was read from
  bool partial = false;            // maps only some of the URDF's revolute joints (test benches)
  double rate_hz = 1000.0;         // setpoint cycle rate
  double heartbeat_hz = 100.0;     // heartbeat frames per bus per second
  double max_bus_load = 0.70;      // budget ceiling per bus
  double plan_max_age_s = 0.05;    // host watchdog: plan older than this -> safe mode
  double feedback_timeout_s = 0.005;  // host watchdog: joint silent this long -> safe mode
  double device_timeout_s = 0.02;  // device watchdog: host silent this long -> damping
  int estop_repeats = 3;           // cycles on which an e-stop frame is (re)sent
  SafeMode safe_mode = SafeMode::kDamping;
  double damping_kd = 2.0;         // N m s / rad, safe damping (host safe setpoints and device)
  double hold_kp = 20.0;           // N m / rad, hold-last-position gains
  double hold_kd = 2.0;
  double kp_max = 1000.0;          // default gain ceilings (per joint override possible)
  double kd_max = 50.0;
  double position_margin = 0.1;    // rad, encoding range beyond the URDF limits
  double over_range = 1.25;        // encoding range of v and tau relative to their limits
  std::vector<BusConfig> buses;
  std::vector<JointConfig> joints;  // in config order

  int joint_index(const std::string& name) const;  // -1 if absent
};

// Reads the YAML bus config (limits still zero: see apply_limits).
BridgeConfig load_config(const std::string& yaml_path);

// Limits of one revolute joint as the URDF states them.
struct NamedLimits {
  std::string name;
  double lower = 0, upper = 0, velocity = 0, effort = 0;
};
// Sets every joint's limits; the config must map exactly these joints (source names them in errors),
// or a subset of them if the config says `partial: true`.
void apply_limits(BridgeConfig& cfg, const std::vector<NamedLimits>& limits, const std::string& source);
// The revolute joints of a URDF (urdfdom; in urdf_limits.cpp, library fb_urdf).
std::vector<NamedLimits> read_urdf_limits(const std::string& urdf_path);
// The same list from a YAML file written by fb_export_limits (for static guest binaries that cannot
// link urdfdom): joint_name: {lower, upper, velocity, effort}.
std::vector<NamedLimits> read_limits_yaml(const std::string& path);

// load_config + apply_limits(read_urdf_limits(urdf_path)) (needs fb_urdf).
BridgeConfig load_config(const std::string& yaml_path, const std::string& urdf_path);

}  // namespace fb
