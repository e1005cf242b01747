// Saturating fixed-point quantisation of a float onto an unsigned n-bit code over [lo, hi].
//
// code = round((x - lo) / step), step = (hi - lo) / (2^bits - 1), clamped to [0, 2^bits - 1]:
// values outside the range saturate at its ends (never wrap); NaN maps to the code of lo.
// decode(encode(x)) differs from clamp(x, lo, hi) by at most step / 2.
#pragma once
#include <cstdint>

namespace fb {

struct FixedRange {
  float lo = 0.f;
  float hi = 1.f;
  uint8_t bits = 16;

  constexpr uint32_t max_code() const { return (uint32_t{1} << bits) - 1u; }
  constexpr float step() const { return (hi - lo) / static_cast<float>(max_code()); }

  constexpr uint32_t encode(float x) const {
    const float u = (x - lo) / step();
    if (!(u > 0.f)) return 0u;  // also catches NaN
    if (u >= static_cast<float>(max_code())) return max_code();
    return static_cast<uint32_t>(u + 0.5f);
  }
  constexpr float decode(uint32_t code) const {
    if (code > max_code()) code = max_code();
    return lo + static_cast<float>(code) * step();
  }
};

}  // namespace fb
