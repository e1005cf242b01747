// The host's 1 kHz loop: one thread, one pass per period over every bus socket:
//   drain RX of all buses -> Bridge::cycle -> send the outbox,
// woken by clock_nanosleep(TIMER_ABSTIME) on CLOCK_MONOTONIC. Records the wake-up lateness and the
// period and the cost (drain + cycle + flush) of every cycle into buffers sized at construction (no allocation while running).
#pragma once
#include <time.h>

#include <cstdint>
#include <vector>

#include "firmware_bridge/bridge.hpp"
#include "firmware_bridge/transport.hpp"

namespace fb {

int64_t monotonic_ns() noexcept;
void sleep_until_ns(int64_t t_ns) noexcept;

struct TimingSummary {
  double median_us = 0, p99_us = 0, max_us = 0;
  size_t n = 0;
};
// Summary of absolute deviations |x - nominal| (sorts a copy: not for the real-time path).
TimingSummary summarize_abs(const std::vector<int64_t>& samples_ns, int64_t nominal_ns, size_t n);

class HostLoop {
 public:
  HostLoop(Bridge& bridge, Transport& transport, size_t max_cycles);

  void drain() noexcept;               // all pending RX frames of every bus into the bridge
  void flush() noexcept;               // the outbox onto the buses, then clears it
  void iterate(int64_t now_ns) noexcept { drain(); bridge_.cycle(now_ns); flush(); }

  // Runs `cycles` periods from the next period boundary. hook(i, now_ns) runs before each cycle
  // (test and operator actions); returning false stops the loop.
  template <class Hook>
  uint64_t run(uint64_t cycles, Hook&& hook) noexcept {
    const int64_t period = bridge_.model().period_ns;
    int64_t deadline = monotonic_ns() + period;
    int64_t prev = 0;
    uint64_t i = 0;
    for (; i < cycles; ++i) {
      sleep_until_ns(deadline);
      const int64_t now = monotonic_ns();
      if (n_ < late_.size()) {
        late_[n_] = now - deadline;
        period_[n_] = prev ? now - prev : period;
        ++n_;
      }
      prev = now;
      if (now - deadline > period) ++overruns_;
      if (!hook(i, now)) break;
      iterate(now);
      if (n_ <= cost_.size() && n_ > 0) cost_[n_ - 1] = monotonic_ns() - now;
      deadline += period;
      if (now - deadline > 10 * period) deadline = now + period;  // far behind: do not burst
    }
    return i;
  }

  const std::vector<int64_t>& lateness_ns() const { return late_; }
  const std::vector<int64_t>& period_ns() const { return period_; }
  const std::vector<int64_t>& cost_ns() const { return cost_; }  // drain + cycle + flush, per cycle
  size_t samples() const { return n_; }
  uint64_t overruns() const { return overruns_; }
  uint64_t rx_errors() const { return rx_errors_; }

 private:
  Bridge& bridge_;
  Transport& tr_;
  std::vector<int64_t> late_, period_, cost_;
  size_t n_ = 0;
  uint64_t overruns_ = 0;
  uint64_t rx_errors_ = 0;
};

}  // namespace fb
