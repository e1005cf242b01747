// Central finite differences on the configuration manifold (perturbations go through the
// generated `integrate`, never into quaternion coordinates), and the comparison used by the
// derivative tests: relative error against the largest finite-difference entry, floored.
#pragma once

#include <functional>

#include "robot_fixture.hpp"

namespace test {

inline constexpr double kStep = 5e-6;  // about eps^(1/3): truncation and rounding balanced
inline constexpr double kDerivativeFloor = 1.0;      // natural units of each output
inline constexpr double kDerivativeTolerance = 1e-6;

using VectorFn = std::function<VectorXd(const VectorXd&)>;

inline VectorXd integrate(const VectorXd& q, const VectorXd& dv) {
  VectorXd out(robot::nq);
  call("integrate", {q.data(), dv.data()}, {out.data()});
  return out;
}

struct FiniteDifference {
  MatrixXd jacobian;
  std::vector<bool> changed;  // did perturbing direction k change the output at all
};

// d f / d x for x a configuration (tangent directions) or a plain vector.
inline FiniteDifference finite_difference(const VectorFn& f, const VectorXd& x, bool configuration) {
  const int n = configuration ? robot::nv : static_cast<int>(x.size());
  FiniteDifference fd;
  for (int k = 0; k < n; ++k) {
    VectorXd plus = x, minus = x;
    if (configuration) {
      const VectorXd e = VectorXd::Unit(n, k) * kStep;
      plus = integrate(x, e), minus = integrate(x, -e);
    } else {
      plus[k] += kStep, minus[k] -= kStep;
    }
    const VectorXd fp = f(plus), fm = f(minus);
    if (k == 0) fd.jacobian.resize(fp.size(), n);
    fd.jacobian.col(k) = (fp - fm) / (2 * kStep);
    fd.changed.push_back((fp - fm).lpNorm<Eigen::Infinity>() > 0);
  }
  return fd;
}

// Checks analytic against finite differences, and that the test is not vacuous: a direction
// whose analytic column is non-zero must have moved the output, and some direction must have.
inline void expect_derivative(const std::string& what, const MatrixXd& analytic, const FiniteDifference& fd,
                              double* worst = nullptr) {
  ASSERT_EQ(analytic.rows(), fd.jacobian.rows()) << what;
  ASSERT_EQ(analytic.cols(), fd.jacobian.cols()) << what;
  const double scale = std::max(fd.jacobian.lpNorm<Eigen::Infinity>(), kDerivativeFloor);
  const double error = (analytic - fd.jacobian).lpNorm<Eigen::Infinity>() / scale;
  EXPECT_LE(error, kDerivativeTolerance) << what << ": relative error against finite differences";
  bool any = false;
  for (int k = 0; k < analytic.cols(); ++k) {
    any = any || fd.changed[k];
    if (analytic.col(k).lpNorm<Eigen::Infinity>() > 1e-9 * scale) {
      EXPECT_TRUE(fd.changed[k]) << what << ": perturbing direction " << k << " changed nothing";
    }
  }
  EXPECT_TRUE(any) << what << ": no perturbation changed the output";
  if (worst != nullptr) *worst = std::max(*worst, error);
}


}  // namespace test
