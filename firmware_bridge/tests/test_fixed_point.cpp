#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "firmware_bridge/fixed_point.hpp"

using fb::FixedRange;

TEST(FixedPoint, ExtremesRoundTripExactly) {
  for (uint8_t bits : {4, 8, 10, 12, 16}) {
    const FixedRange r{-2.5f, 1.75f, bits};
    EXPECT_EQ(r.encode(r.lo), 0u);
    EXPECT_EQ(r.encode(r.hi), r.max_code());
    EXPECT_FLOAT_EQ(r.decode(0), r.lo);
    EXPECT_NEAR(r.decode(r.max_code()), r.hi, 1e-6);
  }
}

TEST(FixedPoint, QuantisationWithinHalfStep) {
  for (uint8_t bits : {8, 10, 12, 16}) {
    const FixedRange r{-3.1f, 2.2f, bits};
    double worst = 0;
    for (int i = 0; i <= 100000; ++i) {
      const float x = r.lo + (r.hi - r.lo) * float(i) / 100000.f;
      worst = std::max(worst, std::fabs(double(r.decode(r.encode(x))) - double(x)));
    }
    // Half a step, plus a few float roundings of the largest magnitude in the range.
    const double ulps = 4 * std::numeric_limits<float>::epsilon() * std::max(std::fabs(r.lo), std::fabs(r.hi));
    EXPECT_LE(worst, 0.5 * r.step() + ulps) << int(bits) << " bits";
    EXPECT_GT(worst, 0.4 * r.step()) << "sweep should reach the half-step bound (test not vacuous)";
  }
}

TEST(FixedPoint, SaturatesInsteadOfWrapping) {
  const FixedRange r{-1.f, 1.f, 12};
  EXPECT_EQ(r.encode(1.0001f), r.max_code());
  EXPECT_EQ(r.encode(1e30f), r.max_code());
  EXPECT_EQ(r.encode(std::numeric_limits<float>::infinity()), r.max_code());
  EXPECT_EQ(r.encode(-1.0001f), 0u);
  EXPECT_EQ(r.encode(-1e30f), 0u);
  EXPECT_EQ(r.encode(std::numeric_limits<float>::quiet_NaN()), 0u);
  EXPECT_FLOAT_EQ(r.decode(0xFFFFFFFFu), r.decode(r.max_code()));  // out-of-range code saturates too
}
