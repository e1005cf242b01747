#include "firmware_bridge/candump.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace fb {
namespace {
int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
bool fail(std::string* why, const char* msg) {
  if (why) *why = msg;
  return false;
}
}  // namespace

bool parse_candump_line(const std::string& line, LoggedFrame& out, std::string* why) {
  out = LoggedFrame{};
  const char* p = line.c_str();
  while (*p == ' ') ++p;
  if (*p != '(') return fail(why, "expected '(' and a time stamp");
  char* end = nullptr;
  out.t = std::strtod(p + 1, &end);
  if (end == p + 1 || *end != ')') return fail(why, "bad time stamp");
  p = end + 1;
  while (*p == ' ') ++p;
  const char* ifs = p;
  while (*p && *p != ' ') ++p;
  if (p == ifs) return fail(why, "missing interface");
  out.interface.assign(ifs, size_t(p - ifs));
  while (*p == ' ') ++p;
  const char* hash = std::strchr(p, '#');
  if (!hash) return fail(why, "missing '#'");
  const size_t idlen = size_t(hash - p);
  if (idlen != 3 && idlen != 8) return fail(why, "identifier must have 3 or 8 hex digits");
  uint32_t id = 0;
  for (const char* q = p; q < hash; ++q) {
    const int v = hexval(*q);
    if (v < 0) return fail(why, "bad identifier");
    id = id << 4 | uint32_t(v);
  }
  if (idlen == 8 && (id & 0x20000000u)) out.error_frame = true;
  if (idlen == 8 && !out.error_frame) return fail(why, "extended (29-bit) frames are not part of this protocol");
  out.frame.id = out.error_frame ? (id & 0x1FFFFFFFu) : id;
  p = hash + 1;
  if (*p == '#') {  // CAN FD: flags nibble then data
    const int fl = hexval(p[1]);
    if (fl < 0) return fail(why, "bad CAN FD flags");
    out.frame.flags = uint8_t(kFlagFd | ((fl & 1) ? kFlagBrs : 0));
    p += 2;
  } else if (*p == 'R' || *p == 'r') {
    out.rtr = true;
    return true;
  }
  int n = 0;
  while (*p && *p != ' ' && *p != '\n' && *p != '\r') {
    if (*p == '.') { ++p; continue; }
    const int hi = hexval(p[0]), lo = hexval(p[1]);
    if (hi < 0 || lo < 0) return fail(why, "bad data byte");
    if (n >= ((out.frame.flags & kFlagFd) ? 64 : 8)) return fail(why, "too many data bytes");
    out.frame.data[n++] = uint8_t(hi << 4 | lo);
    p += 2;
  }
  out.frame.len = uint8_t(n);
  if ((out.frame.flags & kFlagFd) && !fd_valid_len(n)) return fail(why, "invalid CAN FD length");
  return true;
}

std::string format_candump_line(double t, const std::string& iface, const CanFrame& f) {
  char buf[64 * 2 + 64];
  int k = std::snprintf(buf, sizeof buf, "(%.6f) %s %03X#", t, iface.c_str(), f.id);
  if (f.flags & kFlagFd) k += std::snprintf(buf + k, sizeof buf - size_t(k), "#%X", (f.flags & kFlagBrs) ? 1 : 0);
  for (int i = 0; i < f.len; ++i) k += std::snprintf(buf + k, sizeof buf - size_t(k), "%02X", f.data[i]);
  return std::string(buf, size_t(k));
}

}  // namespace fb
