// The configuration manifold SE(3) x R^n (free-flyer) or R^n: integrate, difference and their
// Jacobians, in Pinocchio's conventions (q = [p, quat xyzw, joints], base velocity in the base
// frame, X' = X exp6(nu)). Hand-written: it has branches near zero rotation that straight-line
// code cannot carry; the generated kernels call it for the base and unroll the joints.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace codegen::lie {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;

struct Pose {
  Matrix3 R;
  Vector3 p;
};

Matrix3 skew(const Vector3& w);
Pose exp6(const Vector6& nu);
Vector6 log6(const Pose& X);
Matrix6 jexp6(const Vector6& nu);  // right Jacobian: exp(nu + d) = exp(nu) exp(jexp6(nu) d)
Matrix6 jlog6(const Pose& X);      // its inverse at nu = log6(X)
Matrix6 adjoint(const Pose& X);    // motion adjoint, [linear; angular]

Pose base_pose(const double* q);                  // from q[0..6]
void set_base(const Pose& X, double* q);          // into q[0..6]

// Base parts (7 coordinates of q, 6 of v); joint parts are plain R^n and done by the caller.
void base_integrate(const double* q, const double* v, double* q_out);
void base_difference(const double* q0, const double* q1, double* v_out);
// 6 x 6 column-major blocks.
void base_integrate_jacobians(const double* q, const double* v, double* dq, double* dv);
void base_difference_jacobians(const double* q0, const double* q1, double* dq0, double* dq1);

}  // namespace codegen::lie
