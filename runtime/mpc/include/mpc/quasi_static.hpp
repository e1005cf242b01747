#pragma once
// Quasi-static joint torques: the torques that hold configuration q at rest (v = 0, a = 0) on a
// contact set, with the contact forces of least weighted norm that balance the unactuated base:
//   g(q) = [0; u] + J(q)^T lambda   =>   J_b^T lambda = g_b (min lambda^T W lambda),  u = g_j - J_j^T lambda,
// W = 1 on surface (6D) contact rows and kPointContactWeight on point (3D) contact rows.
// The initial guess and the control reference of every node (the task's "reference postures
// with gravity-compensating torques").
#include <Eigen/Core>

#include "runtime/multibody/robot_binding.hpp"

namespace mpc {

inline constexpr double kPointContactWeight = 1e4;

/// u (nu) for q (nq) on `set` (nullptr: no contact, u = g_j, the base is not balanced).
/// gravity: the robot's generalized gravity kernel g(q) (nv).
Eigen::VectorXd quasiStaticTorques(const runtime::RobotBinding& robot, const runtime::ContactSetBinding* set,
                                   void (*gravity)(const double* q, double* g), const Eigen::VectorXd& q);

}  // namespace mpc
