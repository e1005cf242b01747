// YAML + URDF loading of the bridge configuration (start-up only).
#include "firmware_bridge/bus_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <set>

namespace fb {
namespace {

struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& field, const std::string& msg) const {
    throw ConfigError(fmt::format("{}: field '{}': {}", file, field, msg));
  }
};

double get_num(const Ctx& c, const YAML::Node& n, const std::string& key, const std::string& path, double def,
               double lo, double hi) {
  const YAML::Node v = n[key];
  if (!v) return def;
  double x = 0;
  try {
    x = v.as<double>();
  } catch (const YAML::Exception&) {
    c.fail(path + key, fmt::format("expected a number, got '{}'", v.Scalar()));
  }
  if (!(x >= lo && x <= hi)) c.fail(path + key, fmt::format("{} is outside [{}, {}]", x, lo, hi));
  return x;
}

std::string get_str(const Ctx& c, const YAML::Node& n, const std::string& key, const std::string& path) {
  const YAML::Node v = n[key];
  if (!v || !v.IsScalar()) c.fail(path + key, "missing (expected a string)");
  return v.Scalar();
}

void check_keys(const Ctx& c, const YAML::Node& n, const std::string& path, std::set<std::string> allowed) {
  if (!n.IsMap()) c.fail(path.empty() ? "<root>" : path, "expected a mapping");
  for (const auto& kv : n) {
    const std::string k = kv.first.Scalar();
    if (!allowed.count(k)) c.fail(path + k, "unknown key");
  }
}

// The bridge-wide sections: rates, partial, timing, safety, gains, encoding.
void read_settings(const Ctx& c, const YAML::Node& root, BridgeConfig& cfg) {
  cfg.rate_hz = get_num(c, root, "rate_hz", "", 1000, 1, 20000);
  cfg.heartbeat_hz = get_num(c, root, "heartbeat_hz", "", 100, 1, 10000);
  cfg.max_bus_load = get_num(c, root, "max_bus_load", "", 0.70, 0.01, 1.0);
  if (const YAML::Node p = root["partial"]) {
    try {
      cfg.partial = p.as<bool>();
    } catch (const YAML::Exception&) {
      c.fail("partial", "expected true or false");
    }
  }
  if (const YAML::Node t = root["timing"]) {
    check_keys(c, t, "timing.", {"plan_max_age_ms", "feedback_timeout_ms", "device_heartbeat_timeout_ms", "estop_repeats"});
    cfg.plan_max_age_s = get_num(c, t, "plan_max_age_ms", "timing.", 50, 0.1, 10000) * 1e-3;
    cfg.feedback_timeout_s = get_num(c, t, "feedback_timeout_ms", "timing.", 5, 0.1, 10000) * 1e-3;
    cfg.device_timeout_s = get_num(c, t, "device_heartbeat_timeout_ms", "timing.", 20, 0.1, 10000) * 1e-3;
    cfg.estop_repeats = int(get_num(c, t, "estop_repeats", "timing.", 3, 1, 100));
  }
  if (const YAML::Node s = root["safety"]) {
    check_keys(c, s, "safety.", {"mode", "damping_kd", "hold_kp", "hold_kd"});
    if (s["mode"]) {
      const std::string m = get_str(c, s, "mode", "safety.");
      if (m == "damping") cfg.safe_mode = SafeMode::kDamping;
      else if (m == "hold") cfg.safe_mode = SafeMode::kHold;
      else c.fail("safety.mode", fmt::format("'{}' is not one of damping, hold", m));
    }
    cfg.damping_kd = get_num(c, s, "damping_kd", "safety.", 2, 0, 1000);
    cfg.hold_kp = get_num(c, s, "hold_kp", "safety.", 20, 0, 10000);
    cfg.hold_kd = get_num(c, s, "hold_kd", "safety.", 2, 0, 1000);
  }
  if (const YAML::Node g = root["gains"]) {
    check_keys(c, g, "gains.", {"kp_max", "kd_max"});
    cfg.kp_max = get_num(c, g, "kp_max", "gains.", 1000, 1e-3, 1e5);
    cfg.kd_max = get_num(c, g, "kd_max", "gains.", 50, 1e-3, 1e4);
  }
  if (const YAML::Node e = root["encoding"]) {
    check_keys(c, e, "encoding.", {"position_margin_rad", "over_range"});
    cfg.position_margin = get_num(c, e, "position_margin_rad", "encoding.", 0.1, 0, 3.2);
    cfg.over_range = get_num(c, e, "over_range", "encoding.", 1.25, 1.0, 4.0);
  }
}

// buses[b]: its interface, mode, bitrates and joints, appended to cfg (after the settings: a
// joint's gain limits default to the bridge's).
void read_bus(const Ctx& c, const YAML::Node& bn, size_t b, std::set<std::string>& ifaces, BridgeConfig& cfg) {
  const std::string path = fmt::format("buses[{}].", b);
  check_keys(c, bn, path, {"name", "interface", "mode", "nominal_bitrate", "data_bitrate", "joints"});
  BusConfig bus;
  bus.interface = get_str(c, bn, "interface", path);
  bus.name = bn["name"] ? get_str(c, bn, "name", path) : bus.interface;
  if (bus.interface.empty() || bus.interface.size() > 15) c.fail(path + "interface", "must be 1..15 characters");
  if (!ifaces.insert(bus.interface).second) c.fail(path + "interface", fmt::format("'{}' used by two buses", bus.interface));
  const std::string mode = get_str(c, bn, "mode", path);
  if (mode == "fd") bus.mode = BusMode::kFd;
  else if (mode == "classic") bus.mode = BusMode::kClassic;
  else c.fail(path + "mode", fmt::format("'{}' is not one of classic, fd", mode));
  bus.nominal_bitrate = get_num(c, bn, "nominal_bitrate", path, 1e6, 1e4, 1e6);
  bus.data_bitrate = get_num(c, bn, "data_bitrate", path, bus.mode == BusMode::kFd ? 5e6 : bus.nominal_bitrate,
                             bus.nominal_bitrate, 12e6);
  const YAML::Node jn = bn["joints"];
  if (!jn || !jn.IsMap() || jn.size() == 0) c.fail(path + "joints", "missing or empty (expected joint_name: {node: id})");
  std::set<int> nodes;
  for (const auto& kv : jn) {
    const std::string jname = kv.first.Scalar();
    const std::string jpath = path + "joints." + jname + ".";
    check_keys(c, kv.second, jpath, {"node", "kp_max", "kd_max"});
    JointConfig j;
    j.name = jname;
    j.bus = int(b);
    if (!kv.second["node"]) c.fail(jpath + "node", "missing");
    j.node_id = int(get_num(c, kv.second, "node", jpath, 0, 1, kMaxNodeId));
    if (double(j.node_id) != kv.second["node"].as<double>()) c.fail(jpath + "node", "must be an integer");
    if (!nodes.insert(j.node_id).second) c.fail(jpath + "node", fmt::format("node {} used twice on bus {}", j.node_id, bus.interface));
    if (cfg.joint_index(jname) >= 0) c.fail(jpath, "joint mapped twice");
    j.limits.kp_max = float(get_num(c, kv.second, "kp_max", jpath, cfg.kp_max, 1e-3, 1e5));
    j.limits.kd_max = float(get_num(c, kv.second, "kd_max", jpath, cfg.kd_max, 1e-3, 1e4));
    bus.joints.push_back(int(cfg.joints.size()));
    cfg.joints.push_back(j);
  }
  cfg.buses.push_back(bus);
}

}  // namespace

int BridgeConfig::joint_index(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return int(i);
  return -1;
}

BridgeConfig load_config(const std::string& yaml_path) {
  Ctx c{yaml_path};
  if (std::filesystem::is_directory(yaml_path)) throw ConfigError(fmt::format("{}: cannot open file (a folder)", yaml_path));
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(fmt::format("{}: cannot open file", yaml_path));
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}: YAML error: {}", yaml_path, e.what()));
  }
  check_keys(c, root, "", {"rate_hz", "heartbeat_hz", "max_bus_load", "partial", "timing", "safety", "gains", "encoding", "buses"});

  BridgeConfig cfg;
  cfg.source = yaml_path;
  read_settings(c, root, cfg);
  const YAML::Node buses = root["buses"];
  if (!buses || !buses.IsSequence() || buses.size() == 0) c.fail("buses", "missing or empty (expected a list of buses)");
  std::set<std::string> ifaces;
  for (size_t b = 0; b < buses.size(); ++b) read_bus(c, buses[b], b, ifaces, cfg);
  return cfg;
}

void apply_limits(BridgeConfig& cfg, const std::vector<NamedLimits>& lims, const std::string& source) {
  // A joint of the config missing from the URDF first: a typo there would otherwise show as
  // the joint it meant being unmapped.
  std::set<std::string> named;
  for (const NamedLimits& nl : lims) named.insert(nl.name);
  for (const JointConfig& j : cfg.joints)
    if (!named.count(j.name))
      throw ConfigError(fmt::format("{}: field 'buses[{}].joints.{}': not a revolute joint of {}", cfg.source, j.bus,
                                    j.name, source));
  for (const NamedLimits& nl : lims) {
    const int idx = cfg.joint_index(nl.name);
    if (idx < 0 && cfg.partial) continue;
    if (idx < 0)
      throw ConfigError(fmt::format("{}: field 'buses': revolute joint '{}' of {} is not mapped to a bus", cfg.source,
                                    nl.name, source));
    if (!(nl.upper > nl.lower) || !(nl.velocity > 0) || !(nl.effort > 0))
      throw ConfigError(fmt::format("{}: joint '{}' has degenerate limits", source, nl.name));
    JointLimits& l = cfg.joints[size_t(idx)].limits;
    l.q_lower = float(nl.lower);
    l.q_upper = float(nl.upper);
    l.v_max = float(nl.velocity);
    l.tau_max = float(nl.effort);
  }
}

std::vector<NamedLimits> read_limits_yaml(const std::string& path) {
  Ctx c{path};
  if (std::filesystem::is_directory(path)) throw ConfigError(fmt::format("{}: cannot open file (a folder)", path));
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}: cannot read limits: {}", path, e.what()));
  }
  if (!root.IsMap()) c.fail("<root>", "expected joint_name: {lower, upper, velocity, effort}");
  std::vector<NamedLimits> out;
  for (const auto& kv : root) {
    NamedLimits l;
    l.name = kv.first.Scalar();
    const std::string p = l.name + ".";
    l.lower = get_num(c, kv.second, "lower", p, NAN, -1e3, 1e3);
    l.upper = get_num(c, kv.second, "upper", p, NAN, -1e3, 1e3);
    l.velocity = get_num(c, kv.second, "velocity", p, NAN, 0, 1e4);
    l.effort = get_num(c, kv.second, "effort", p, NAN, 0, 1e5);
    out.push_back(l);
  }
  return out;
}

}  // namespace fb
