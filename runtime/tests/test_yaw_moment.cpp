// The feet's yaw-moment rows against the corner forces they stand for: every wrench that four
// corner forces inside their friction pyramids make meets every row, the extreme ones with
// equality, and a CoP near a corner leaves the sole little yaw to hold.
#include <gtest/gtest.h>

#include <array>
#include <random>

#include <Eigen/Geometry>

#include "runtime/multibody/residuals_contact.hpp"

using namespace runtime;

namespace {
constexpr double kX = 0.08, kY = 0.05, kMu = 0.7;

using Wrench = Eigen::Matrix<double, 6, 1>;  // [f; tau] about the sole's centre

// The wrench of forces f_i (x, y, z) at the sole's corners (+-X, +-Y).
Wrench cornerWrench(const std::array<Eigen::Vector3d, 4>& f) {
  Wrench w = Wrench::Zero();
  int i = 0;
  for (const double x : {kX, -kX})
    for (const double y : {kY, -kY}) {
      w.head<3>() += f[i];
      w.tail<3>() += Eigen::Vector3d(x, y, 0).cross(f[i]);
      ++i;
    }
  return w;
}

double worstRow(const Wrench& w) { return (ResidualYawMoment(0, kX, kY, kMu).rows() * w).maxCoeff(); }
}  // namespace

TEST(YawMoment, CornerForcesInsideTheirPyramidsMeetEveryRow) {
  std::mt19937 g(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
  for (int trial = 0; trial < 5000; ++trial) {
    std::array<Eigen::Vector3d, 4> f;
    for (auto& fi : f) {
      const double fz = 100.0 * unit(g);
      // Half the samples on the pyramid's edges, where the bounds are reached.
      const double a = trial % 2 ? sym(g) : (sym(g) < 0 ? -1.0 : 1.0);
      const double b = trial % 2 ? sym(g) : (sym(g) < 0 ? -1.0 : 1.0);
      fi = Eigen::Vector3d(a * kMu * fz, b * kMu * fz, fz);
    }
    const Wrench w = cornerWrench(f);
    EXPECT_LE(worstRow(w), 1e-9 * w[2]) << trial;
  }
}

TEST(YawMoment, TheBoundsAreReachedBySlidingCorners) {
  // Every corner pushing tangentially at the pyramid's edge about the centre: the largest yaw
  // moment, mu (X + Y) f_z, sits on the cone's boundary; 1 % more is outside.
  std::array<Eigen::Vector3d, 4> f;
  int i = 0;
  for (const double x : {kX, -kX})
    for (const double y : {kY, -kY}) {
      f[i++] = Eigen::Vector3d(-kMu * 50.0 * (y > 0 ? 1 : -1), kMu * 50.0 * (x > 0 ? 1 : -1), 50.0);
    }
  Wrench w = cornerWrench(f);
  EXPECT_NEAR(w[5], kMu * (kX + kY) * 200.0, 1e-9);
  EXPECT_NEAR(worstRow(w), 0.0, 1e-9);
  w[5] *= 1.01;
  EXPECT_GT(worstRow(w), 0.1);
  w[5] *= -1.0;
  EXPECT_GT(worstRow(w), 0.1);
}

TEST(YawMoment, ACopNearTheHeelCornerHoldsLittleYaw) {
  // The paper plan's left-foot wrench 0.1 s after the step's landing (talos_plan, before this
  // cost): 8.7 N m of yaw with the CoP 8 cm behind the sole's centre and 5 cm inside. Centred,
  // the same yaw moment is well inside the cone.
  Wrench w;
  w << -24.3, 21.2, 202.6, -10.6, 16.5, -8.7;
  EXPECT_NEAR(worstRow(w), 6.3, 0.05);
  w[3] = w[4] = 0.0;
  EXPECT_LT(worstRow(w), -5.0);
}

TEST(YawMoment, RejectsAnEmptySoleOrNoFriction) {
  EXPECT_THROW(ResidualYawMoment(0, 0.0, kY, kMu), std::invalid_argument);
  EXPECT_THROW(ResidualYawMoment(0, kX, kY, 0.0), std::invalid_argument);
}
