// Worst-case bus time of the protocol's periodic traffic, bit stuffing included.
//
// Classic base frame with n data bytes: 47 + 8n bits + floor((34 + 8n - 1) / 4) stuff bits
//   (SOF, ID, RTR, IDE, r0, DLC, data, CRC are stuffed; delimiter, ACK, EOF, 3-bit IFS are not).
// CAN FD base frame, n bytes: nominal rate: 17 arbitration bits + 4 stuff + 13 (CRC delim, ACK,
//   ACK delim, EOF, IFS); data rate (if BRS): ESI + DLC (5) + 8n + floor((5 + 8n) / 4) stuff +
//   4 stuff-count bits + CRC (17 if n <= 16 else 21) + fixed stuff bits (5 or 6).
// Event-driven frames (commands, e-stop, fault reports) are not periodic; the margin below the
// ceiling is their room.
#pragma once
#include <string>
#include <vector>

#include "firmware_bridge/bus_config.hpp"

namespace fb {

int classic_frame_bits(int n);
// Seconds on the wire of one frame.
double frame_time_s(BusMode mode, int n, double nominal_bitrate, double data_bitrate);

struct TrafficLine {
  std::string kind;        // "setpoint", "feedback", "heartbeat"
  int frames_per_cycle = 0;  // per setpoint cycle (heartbeat: 0, see frames_per_s)
  int payload = 0;         // bytes per frame
  double frames_per_s = 0;
  double frame_us = 0;     // wire time of one frame
  double load = 0;         // fraction of the bus
};

struct BusBudget {
  std::string interface;
  std::vector<TrafficLine> lines;
  double load = 0;                  // total fraction
  int setpoint_frames_per_cycle = 0;
  int feedback_frames_per_cycle = 0;
};

// The setpoint frames of one bus for one cycle: payload length of each frame.
std::vector<int> setpoint_frame_lengths(const BridgeConfig& cfg, int bus);
std::vector<BusBudget> compute_budget(const BridgeConfig& cfg);

}  // namespace fb
