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
#include <string>
#include <utility>

#include "firmware_bridge/bridge_model.hpp"
#include "firmware_bridge/candump.hpp"
#include "bridge_cli.hpp"

using namespace fb;

namespace {

// Rows of the CSV from logged frames of the joint buses, with counts of every kind of frame.
class CsvDecoder {
 public:
  CsvDecoder(const BridgeConfig& cfg, const BridgeModel& m, std::ostream& out, std::string log_name)
      : cfg_(cfg), m_(m), out_(out), log_name_(std::move(log_name)) {
    for (size_t b = 0; b < cfg.buses.size(); ++b) bus_of_[cfg.buses[b].interface] = int(b);
    out_ << "time,interface,joint,kind,q,v,tau,kp,kd,temperature,status,seq\n";
  }

  // One line of the log (lineno: its number, for the reports).
  void decode_line(const std::string& text, uint64_t lineno) {
    lineno_ = lineno;
    LoggedFrame lf;
    std::string why;
    if (!parse_candump_line(text, lf, &why)) return bad(why);
    const auto it = bus_of_.find(lf.interface);
    if (it == bus_of_.end()) return count("other_interface");
    if (lf.error_frame) return count("error_frame");
    frame(lf, m_.buses[size_t(it->second)]);
  }

  // "fb_candump_decode: N lines: kind=count ..." on stderr; true if a line or a frame was malformed.
  bool report(uint64_t lines) const {
    std::string summary;
    for (const auto& [k, v] : counts_) summary += fmt::format(" {}={}", k, v);
    fmt::print(stderr, "fb_candump_decode: {} lines:{}\n", lines, summary);
    return counts_.count("malformed") > 0;
  }

 private:
  void count(const char* kind) { ++counts_[kind]; }
  void bad(const std::string& msg) {
    count("malformed");
    fmt::print(stderr, "fb_candump_decode: {}:{}: {}\n", log_name_, lineno_, msg);
  }
  void row(const LoggedFrame& lf, int j, const char* kind, const std::string& fields) {
    out_ << fmt::format("{:.6f},{},{},{},{}\n", lf.t, lf.interface, cfg_.joints[size_t(j)].name, kind, fields);
    count(kind);
  }
  static std::string setpoint_fields(const Setpoint& sp, int seq) {
    return fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},,,{}", sp.q, sp.v, sp.tau_ff, sp.kp, sp.kd, seq);
  }

  void frame(const LoggedFrame& lf, const BusModel& bm) {
    const CanFrame& f = lf.frame;
    if (f.id >= can_id::kSetpointGroup && f.id < can_id::kSetpointGroup + kMaxGroups) return group_setpoint(lf, bm);
    if (f.id > can_id::kSetpoint && f.id <= can_id::kSetpoint + kMaxNodeId) {
      const int j = bm.joint_of_node[f.id - can_id::kSetpoint];
      if (j < 0) return count("unmapped_node");
      if (f.len != 8) return bad("classic setpoint must have 8 bytes");
      uint8_t seq = 0;
      const Setpoint sp = decode_setpoint_slot(m_.joints[size_t(j)].ranges, f.data, &seq, nullptr);
      return row(lf, j, "setpoint", setpoint_fields(sp, seq));
    }
    if (f.id > can_id::kFeedback && f.id <= can_id::kFeedback + kMaxNodeId) {
      const int j = bm.joint_of_node[f.id - can_id::kFeedback];
      if (j < 0) return count("unmapped_node");
      if (f.len != 8) return bad("feedback must have 8 bytes");
      const Feedback d = decode_feedback(m_.joints[size_t(j)].ranges, f.data);
      return row(lf, j, "feedback",
                 fmt::format("{:.6g},{:.6g},{:.6g},,,{:.0f},0x{:02x},{}", d.q, d.v, d.tau, d.temperature, d.status, d.seq_echo));
    }
    if (f.id > can_id::kFault && f.id <= can_id::kFault + kMaxNodeId) {
      const int j = bm.joint_of_node[f.id - can_id::kFault];
      FaultReport r;
      if (j < 0) return count("unmapped_node");
      if (!parse_fault(f, r)) return bad("bad fault report");
      return row(lf, j, "fault", fmt::format(",,,,,,0x{:02x},{}", int(r.code), r.detail));
    }
    if (f.id == can_id::kHeartbeat) return count("heartbeat");
    if (f.id == can_id::kEStop) return count("estop");
    if (f.id >= can_id::kCommand && f.id <= can_id::kCommand + kMaxNodeId) return count("command");
    count("unknown_id");
  }

  // A CAN FD group frame: one row per slot of its mask.
  void group_setpoint(const LoggedFrame& lf, const BusModel& bm) {
    const CanFrame& f = lf.frame;
    const int g = int(f.id - can_id::kSetpointGroup);
    if (!(f.flags & kFlagFd) || f.len < kGroupHeaderLen) return bad("group setpoint frame too short or not CAN FD");
    for (int s = 0; s < kSlotsPerGroup; ++s) {
      if (!(f.data[2] & (1u << s))) continue;
      const int node = g * kSlotsPerGroup + s + 1;
      const int j = node <= kMaxNodeId ? bm.joint_of_node[size_t(node)] : -1;
      if (j < 0) {
        bad(fmt::format("group slot for unmapped node {}", node));
        continue;
      }
      if (f.len < kGroupHeaderLen + kSlotLen * (s + 1)) return bad("group frame shorter than its slot mask");
      const Setpoint sp =
          decode_setpoint_slot(m_.joints[size_t(j)].ranges, f.data + kGroupHeaderLen + kSlotLen * s, nullptr, nullptr);
      row(lf, j, "setpoint", setpoint_fields(sp, group_seq(f)));
    }
  }

  const BridgeConfig& cfg_;
  const BridgeModel& m_;
  std::ostream& out_;
  std::string log_name_;
  std::map<std::string, int> bus_of_;
  std::map<std::string, uint64_t> counts_;
  uint64_t lineno_ = 0;
};

}  // namespace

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
  CsvDecoder decoder(cfg, m, out_path == "-" ? std::cout : fout, log_path);
  std::string line;
  uint64_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty()) decoder.decode_line(line, lineno);
  }
  return decoder.report(lineno) ? 3 : 0;
}
