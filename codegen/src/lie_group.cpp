#include "codegen/lie_group.hpp"

#include <cmath>

namespace codegen::lie {
namespace {

// Coefficients that are 0/0 at theta = 0 switch to their Taylor series below this angle.
constexpr double kSmallAngle = 1e-4;

struct SO3Coefficients {
  double a;  // (1 - cos t) / t^2
  double b;  // (t - sin t) / t^3
};
SO3Coefficients so3_coefficients(double t) {
  if (t < kSmallAngle) return {0.5 - t * t / 24.0, 1.0 / 6.0 - t * t / 120.0};
  return {(1 - std::cos(t)) / (t * t), (t - std::sin(t)) / (t * t * t)};
}

Matrix3 so3_right_jacobian(const Vector3& w) {
  const auto [a, b] = so3_coefficients(w.norm());
  const Matrix3 W = skew(w);
  return Matrix3::Identity() - a * W + b * W * W;
}

// Barfoot's Q(rho, phi) of the SE(3) left Jacobian (State Estimation for Robotics, eq. 7.86).
Matrix3 se3_q(const Vector3& rho, const Vector3& phi) {
  const double t = phi.norm();
  double c1, c2, c3;
  if (t < kSmallAngle) {
    c1 = 1.0 / 6.0 - t * t / 120.0, c2 = 1.0 / 24.0 - t * t / 720.0, c3 = 1.0 / 120.0 - t * t / 2520.0;
  } else {
    const double s = std::sin(t), c = std::cos(t), t2 = t * t;
    c1 = (t - s) / (t2 * t), c2 = (t2 + 2 * c - 2) / (2 * t2 * t2), c3 = (2 * t - 3 * s + t * c) / (2 * t2 * t2 * t);
  }
  const Matrix3 P = skew(phi), Rh = skew(rho);
  return 0.5 * Rh + c1 * (P * Rh + Rh * P + P * Rh * P) + c2 * (P * P * Rh + Rh * P * P - 3 * P * Rh * P) +
         c3 * (P * Rh * P * P + P * P * Rh * P);
}

Pose inverse(const Pose& X) { return {X.R.transpose(), -X.R.transpose() * X.p}; }

}  // namespace

Matrix3 skew(const Vector3& w) {
  Matrix3 S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

Pose exp6(const Vector6& nu) {
  const Vector3 v = nu.head<3>(), w = nu.tail<3>();
  const double t = w.norm();
  const auto [a, b] = so3_coefficients(t);
  const Matrix3 W = skew(w);
  const Matrix3 R = t < kSmallAngle ? Matrix3(Matrix3::Identity() + W + 0.5 * W * W)
                                    : Matrix3(Eigen::AngleAxisd(t, w / t).toRotationMatrix());
  return {R, (Matrix3::Identity() + a * W + b * W * W) * v};
}

Vector6 log6(const Pose& X) {
  const Eigen::AngleAxisd aa(X.R);
  Vector3 w = aa.angle() * aa.axis();
  const double t = w.norm();
  const Matrix3 W = skew(w);
  // V^{-1} = I - W/2 + (1/t^2)(1 - t sin t / (2 (1 - cos t))) W^2
  const double k = t < kSmallAngle ? 1.0 / 12.0 + t * t / 720.0
                                   : (1 - t * std::sin(t) / (2 * (1 - std::cos(t)))) / (t * t);
  Vector6 nu;
  nu << (Matrix3::Identity() - 0.5 * W + k * W * W) * X.p, w;
  return nu;
}

Matrix6 jexp6(const Vector6& nu) {
  // J_r(xi) = J_l(-xi) = [[J_r(phi), Q(-rho, -phi)], [0, J_r(phi)]]
  const Vector3 rho = nu.head<3>(), phi = nu.tail<3>();
  const Matrix3 Jr = so3_right_jacobian(phi);
  Matrix6 J = Matrix6::Zero();
  J.topLeftCorner<3, 3>() = Jr;
  J.bottomRightCorner<3, 3>() = Jr;
  J.topRightCorner<3, 3>() = se3_q(-rho, -phi);
  return J;
}

Matrix6 jlog6(const Pose& X) {
  const Matrix6 J = jexp6(log6(X));
  // Block upper-triangular inverse: [[A, B], [0, A]]^-1 = [[A^-1, -A^-1 B A^-1], [0, A^-1]].
  const Matrix3 Ai = J.topLeftCorner<3, 3>().inverse();
  Matrix6 inv = Matrix6::Zero();
  inv.topLeftCorner<3, 3>() = Ai;
  inv.bottomRightCorner<3, 3>() = Ai;
  inv.topRightCorner<3, 3>() = -Ai * J.topRightCorner<3, 3>() * Ai;
  return inv;
}

Matrix6 adjoint(const Pose& X) {
  Matrix6 A = Matrix6::Zero();
  A.topLeftCorner<3, 3>() = X.R;
  A.bottomRightCorner<3, 3>() = X.R;
  A.topRightCorner<3, 3>() = skew(X.p) * X.R;
  return A;
}

Pose base_pose(const double* q) {
  const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
  return {quat.toRotationMatrix(), Vector3(q[0], q[1], q[2])};
}

void set_base(const Pose& X, double* q) {
  Eigen::Quaterniond quat(X.R);
  quat.normalize();
  if (quat.w() < 0) quat.coeffs() *= -1;  // one representative for each rotation
  q[0] = X.p.x(), q[1] = X.p.y(), q[2] = X.p.z();
  q[3] = quat.x(), q[4] = quat.y(), q[5] = quat.z(), q[6] = quat.w();
}

void base_integrate(const double* q, const double* v, double* q_out) {
  const Pose X = base_pose(q), D = exp6(Eigen::Map<const Vector6>(v));
  set_base({X.R * D.R, X.R * D.p + X.p}, q_out);
}

void base_difference(const double* q0, const double* q1, double* v_out) {
  const Pose X0 = base_pose(q0), X1 = base_pose(q1);
  Eigen::Map<Vector6>{v_out} = log6({X0.R.transpose() * X1.R, X0.R.transpose() * (X1.p - X0.p)});
}

void base_integrate_jacobians(const double*, const double* v, double* dq, double* dv) {
  // In tangent coordinates the Jacobians of X exp(v) do not depend on X.
  const Vector6 nu = Eigen::Map<const Vector6>(v);
  Eigen::Map<Matrix6>{dq} = adjoint(inverse(exp6(nu)));
  Eigen::Map<Matrix6>{dv} = jexp6(nu);
}

void base_difference_jacobians(const double* q0, const double* q1, double* dq0, double* dq1) {
  const Pose X0 = base_pose(q0), X1 = base_pose(q1);
  const Pose D{X0.R.transpose() * X1.R, X0.R.transpose() * (X1.p - X0.p)};
  const Matrix6 Jl = jlog6(D);
  Eigen::Map<Matrix6>{dq1} = Jl;
  Eigen::Map<Matrix6>{dq0} = -Jl * adjoint(inverse(D));
}

}  // namespace codegen::lie
