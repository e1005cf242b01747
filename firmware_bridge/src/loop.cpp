#include "firmware_bridge/loop.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>

namespace fb {

int64_t monotonic_ns() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_ns(int64_t t_ns) noexcept {
  timespec ts{time_t(t_ns / 1'000'000'000), long(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

TimingSummary summarize_abs(const std::vector<int64_t>& s, int64_t nominal, size_t n) {
  TimingSummary r;
  n = std::min(n, s.size());
  if (n == 0) return r;
  std::vector<int64_t> d(n);
  for (size_t i = 0; i < n; ++i) d[i] = std::llabs(s[i] - nominal);
  std::sort(d.begin(), d.end());
  r.n = n;
  r.median_us = double(d[n / 2]) * 1e-3;
  r.p99_us = double(d[std::min(n - 1, size_t(0.99 * double(n)))]) * 1e-3;
  r.max_us = double(d.back()) * 1e-3;
  return r;
}

HostLoop::HostLoop(Bridge& bridge, Transport& transport, size_t max_cycles)
    : bridge_(bridge), tr_(transport), late_(max_cycles), period_(max_cycles), cost_(max_cycles) {}

void HostLoop::drain() noexcept {
  for (int b = 0; b < tr_.n_buses(); ++b) {
    CanFrame f;
    int64_t t = 0;
    BusError e = BusError::kNone;
    for (int k = 0; k < 4 * kMaxOutFrames; ++k) {  // bounded: a flooded bus cannot starve the loop
      const int rc = tr_.receive(b, f, t, e);
      if (rc == 0) break;
      if (rc == 1) bridge_.on_frame(b, f, t);
      else if (rc == 2) bridge_.on_bus_error(b, e, monotonic_ns());
      else { ++rx_errors_; break; }
    }
  }
}

void HostLoop::flush() noexcept {
  Outbox& ob = bridge_.outbox();
  for (int b = 0; b < tr_.n_buses(); ++b)
    for (int k = 0; k < ob.count[size_t(b)]; ++k) bridge_.on_send_result(b, tr_.send(b, ob.frames[size_t(b)][size_t(k)]));
  ob.clear();
}

}  // namespace fb
