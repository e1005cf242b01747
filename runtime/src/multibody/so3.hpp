#pragma once
// SO(3) logarithm and the inverse of its right Jacobian (Pinocchio's log3 / Jlog3 conventions):
//   log3(R) = theta * axis,  d log3(R Exp(dw)) / d dw = Jlog3(log3(R)).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace runtime::so3 {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

inline Eigen::Vector3d log3(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d axis_sin(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin(theta) axis
  const double s = 0.5 * axis_sin.norm(), c = 0.5 * (R.trace() - 1.0);
  const double theta = std::atan2(s, c);
  if (theta > M_PI - 1e-3) {  // near pi: sin(theta) loses the axis; use Eigen's robust decomposition
    const Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
  }
  const double k = theta < 1e-6 ? 0.5 * (1.0 + theta * theta / 6.0) : 0.5 * theta / s;
  return k * axis_sin;
}

inline Eigen::Matrix3d Jlog3(const Eigen::Vector3d& w) {
  const double t2 = w.squaredNorm(), t = std::sqrt(t2);
  const double a = t < 1e-4 ? 1.0 / 12.0 + t2 / 720.0 : 1.0 / t2 - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
  const Eigen::Matrix3d S = skew(w);
  return Eigen::Matrix3d::Identity() + 0.5 * S + a * S * S;
}

}  // namespace runtime::so3
