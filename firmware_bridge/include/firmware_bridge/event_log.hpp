// Single-producer single-consumer ring of safety events: the 1 kHz loop pushes (never blocks,
// never allocates; a full ring counts drops), a non-real-time thread pops and prints.
#pragma once
#include <array>
#include <atomic>
#include <cstdint>

namespace fb {

enum class BridgeState : uint8_t { kDisabled = 0, kActive = 1, kSafe = 2, kEStop = 3 };
const char* state_name(BridgeState s);

// Causes of a transition (bit set; an event carries one).
namespace cause {
inline constexpr uint32_t kPlanStale = 1u << 0;
inline constexpr uint32_t kNoPlan = 1u << 1;
inline constexpr uint32_t kFeedbackLost = 1u << 2;
inline constexpr uint32_t kBusOff = 1u << 3;
inline constexpr uint32_t kErrorPassive = 1u << 4;
inline constexpr uint32_t kEStopRequest = 1u << 5;
inline constexpr uint32_t kPolicyInvalid = 1u << 6;
inline constexpr uint32_t kTxError = 1u << 7;
inline constexpr uint32_t kDeviceFault = 1u << 8;
inline constexpr uint32_t kEnableRequest = 1u << 9;
inline constexpr uint32_t kDisableRequest = 1u << 10;
inline constexpr uint32_t kFeedbackResumed = 1u << 11;
inline constexpr uint32_t kEnableRefused = 1u << 12;
}  // namespace cause
const char* cause_name(uint32_t single_cause);

struct Event {
  int64_t t_ns = 0;
  BridgeState from = BridgeState::kDisabled, to = BridgeState::kDisabled;
  uint32_t cause = 0;
  int16_t joint = -1;   // joint index the cause refers to, or -1
  int16_t bus = -1;     // bus index, or -1
  uint32_t detail = 0;  // cause-specific (fault code, blocking causes of a refused enable, ...)
};

template <int N>
class SpscRing {
  static_assert((N & (N - 1)) == 0, "N must be a power of two");

 public:
  bool push(const Event& e) noexcept {
    const uint32_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) == N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    buf_[h & (N - 1)] = e;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  bool pop(Event& e) noexcept {
    const uint32_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    e = buf_[t & (N - 1)];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  uint32_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::array<Event, N> buf_{};
  std::atomic<uint32_t> head_{0}, tail_{0}, dropped_{0};
};

using EventLog = SpscRing<256>;

}  // namespace fb
