// fb_candump_decode: turns a `candump -L` log of the joint buses into per-joint CSV
//   time,interface,joint,kind,q,v,tau,kp,kd,temperature,status,seq
// kind: setpoint (one row per joint of a group frame), feedback, fault, command. Frames of other
// kinds (heartbeat, e-stop) are counted; malformed lines or frames are reported with their line.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "firmware_bridge/bridge_model.hpp"
#include "firmware_bridge/candump.hpp"
#include "bridge_cli.hpp"

using namespace fb;

int main(int argc, char** argv) {
  CLI::App app{"Decode a candump -L log of the firmware_bridge protocol into per-joint CSV"};
  app.footer("Exit status: 0 decoded, 3 decoded with malformed frames (counted), 1 error.");
  BridgeFiles files;
  std::string log_path, out_path = "-";
  app.add_option("log", log_path, "candump -L log file ('-' = stdin)")->required();
  files.add_options(app);
  app.add_option("-o,--output", out_path, "CSV file ('-' = stdout)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  BridgeConfig cfg;
  BridgeModel m;
  if (!files.load("fb_candump_decode", cfg, m)) return 1;
  std::map<std::string, int> bus_of;
  for (size_t b = 0; b < cfg.buses.size(); ++b) bus_of[cfg.buses[b].interface] = int(b);

  std::ifstream fin;
  if (log_path != "-") {
    if (!std::filesystem::is_directory(log_path)) fin.open(log_path);
    if (!fin.is_open()) {
      fmt::print(stderr, "fb_candump_decode: {}: cannot open\n", log_path);
      return 1;
    }
  }
  std::istream& in = log_path == "-" ? std::cin : fin;
  std::ofstream fout;
  if (out_path != "-") {
    fout.open(out_path);
    if (!fout) {
      fmt::print(stderr, "fb_candump_decode: {}: cannot write\n", out_path);
      return 1;
    }
  }
  std::ostream& out = out_path == "-" ? std::cout : fout;
  out << "time,interface,joint,kind,q,v,tau,kp,kd,temperature,status,seq\n";

  std::map<std::string, uint64_t> counts;
  std::string line, why;
  uint64_t lineno = 0;
  auto bad = [&](const std::string& msg) {
    ++counts["malformed"];
    fmt::print(stderr, "fb_candump_decode: {}:{}: {}\n", log_path, lineno, msg);
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    LoggedFrame lf;
    if (!parse_candump_line(line, lf, &why)) { bad(why); continue; }
    const auto it = bus_of.find(lf.interface);
    if (it == bus_of.end()) { ++counts["other_interface"]; continue; }
    if (lf.error_frame) { ++counts["error_frame"]; continue; }
    const int b = it->second;
    const BusModel& bm = m.buses[size_t(b)];
    const CanFrame& f = lf.frame;
    auto name = [&](int j) { return cfg.joints[size_t(j)].name; };
    auto row = [&](int j, const char* kind, const std::string& fields) {
      out << fmt::format("{:.6f},{},{},{},{}\n", lf.t, lf.interface, name(j), kind, fields);
      ++counts[kind];
    };
    if (f.id >= can_id::kSetpointGroup && f.id < can_id::kSetpointGroup + kMaxGroups) {
      const int g = int(f.id - can_id::kSetpointGroup);
      if (!(f.flags & kFlagFd) || f.len < kGroupHeaderLen) { bad("group setpoint frame too short or not CAN FD"); continue; }
      for (int s = 0; s < kSlotsPerGroup; ++s) {
        if (!(f.data[2] & (1u << s))) continue;
        const int node = g * kSlotsPerGroup + s + 1;
        const int j = node <= kMaxNodeId ? bm.joint_of_node[size_t(node)] : -1;
        if (j < 0) { bad(fmt::format("group slot for unmapped node {}", node)); continue; }
        if (f.len < kGroupHeaderLen + kSlotLen * (s + 1)) { bad("group frame shorter than its slot mask"); break; }
        const Setpoint sp = decode_setpoint_slot(m.joints[size_t(j)].ranges, f.data + kGroupHeaderLen + kSlotLen * s, nullptr, nullptr);
        row(j, "setpoint", fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},,,{}", sp.q, sp.v, sp.tau_ff, sp.kp, sp.kd, group_seq(f)));
      }
    } else if (f.id > can_id::kSetpoint && f.id <= can_id::kSetpoint + kMaxNodeId) {
      const int j = bm.joint_of_node[f.id - can_id::kSetpoint];
      if (j < 0) { ++counts["unmapped_node"]; continue; }
      if (f.len != 8) { bad("classic setpoint must have 8 bytes"); continue; }
      uint8_t seq = 0;
      const Setpoint sp = decode_setpoint_slot(m.joints[size_t(j)].ranges, f.data, &seq, nullptr);
      row(j, "setpoint", fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},,,{}", sp.q, sp.v, sp.tau_ff, sp.kp, sp.kd, seq));
    } else if (f.id > can_id::kFeedback && f.id <= can_id::kFeedback + kMaxNodeId) {
      const int j = bm.joint_of_node[f.id - can_id::kFeedback];
      if (j < 0) { ++counts["unmapped_node"]; continue; }
      if (f.len != 8) { bad("feedback must have 8 bytes"); continue; }
      const Feedback d = decode_feedback(m.joints[size_t(j)].ranges, f.data);
      row(j, "feedback", fmt::format("{:.6g},{:.6g},{:.6g},,,{:.0f},0x{:02x},{}", d.q, d.v, d.tau, d.temperature, d.status, d.seq_echo));
    } else if (f.id > can_id::kFault && f.id <= can_id::kFault + kMaxNodeId) {
      const int j = bm.joint_of_node[f.id - can_id::kFault];
      FaultReport r;
      if (j < 0) { ++counts["unmapped_node"]; continue; }
      if (!parse_fault(f, r)) { bad("bad fault report"); continue; }
      row(j, "fault", fmt::format(",,,,,,0x{:02x},{}", int(r.code), r.detail));
    } else if (f.id == can_id::kHeartbeat) {
      ++counts["heartbeat"];
    } else if (f.id == can_id::kEStop) {
      ++counts["estop"];
    } else if (f.id >= can_id::kCommand && f.id <= can_id::kCommand + kMaxNodeId) {
      ++counts["command"];
    } else {
      ++counts["unknown_id"];
    }
  }
  std::string summary;
  for (const auto& [k, v] : counts) summary += fmt::format(" {}={}", k, v);
  fmt::print(stderr, "fb_candump_decode: {} lines:{}\n", lineno, summary);
  return counts.count("malformed") ? 3 : 0;
}
