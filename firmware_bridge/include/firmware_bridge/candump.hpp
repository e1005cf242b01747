// candump -L log lines ("(1436509052.249713) can0 123#DEADBEEF", CAN FD "... 123##1DEADBEEF")
// to and from CanFrame.
#pragma once
#include <string>

#include "firmware_bridge/can_frame.hpp"

namespace fb {

struct LoggedFrame {
  double t = 0;           // seconds, as logged
  std::string interface;
  CanFrame frame;
  bool error_frame = false;  // CAN_ERR_FLAG set (id then holds the error class bits)
  bool rtr = false;
};

// Parses one line; returns false (and sets *why) if the line is not a candump -L frame.
bool parse_candump_line(const std::string& line, LoggedFrame& out, std::string* why);
std::string format_candump_line(double t, const std::string& interface, const CanFrame& f);

}  // namespace fb
