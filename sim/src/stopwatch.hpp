// Wall time of the closed loop's replans.
#pragma once
#include <chrono>

namespace sim::talos {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace sim::talos
