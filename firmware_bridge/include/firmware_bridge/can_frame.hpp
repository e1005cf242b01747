// Plain CAN / CAN FD frame, independent of any OS header so the device core builds for an MCU.
#pragma once
#include <cstdint>

namespace fb {

inline constexpr int kMaxClassicLen = 8;
inline constexpr int kMaxFdLen = 64;

struct CanFrame {
  uint32_t id = 0;      // 11-bit identifier (this protocol uses base format only)
  uint8_t len = 0;      // payload bytes: 0..8 classic, one of 0..8,12,16,20,24,32,48,64 for FD
  uint8_t flags = 0;    // kFlagFd | kFlagBrs
  uint8_t pad[2] = {0, 0};
  uint8_t data[kMaxFdLen] = {};
};

inline constexpr uint8_t kFlagFd = 0x1;   // frame is CAN FD (FDF set)
inline constexpr uint8_t kFlagBrs = 0x2;  // bit-rate switch in the data phase

// Smallest valid CAN FD payload length >= n (n <= 64).
constexpr uint8_t fd_round_len(int n) {
  constexpr uint8_t kLens[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (uint8_t l : kLens)
    if (l >= n) return l;
  return 64;
}
constexpr bool fd_valid_len(int n) { return n >= 0 && n <= 64 && fd_round_len(n) == n; }

}  // namespace fb
