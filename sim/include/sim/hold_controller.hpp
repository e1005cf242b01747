// Baseline controller ("--controller hold"): joint PD towards a posture (half_sitting) plus
// torques that compensate gravity with both feet in contact, from the generated kernels:
//     g(q) = S^T tau + J_c(q)^T lambda,   lambda = min-norm solution of the 6 base rows,
//     tau  = g_joints(q) - J_c,joints(q)^T lambda
// (J_c: feet_2x6d contact Jacobian, local frames). It writes a one-knot policy through the
// same runtime::io interface the receding-horizon controller uses: u* = tau, K = [-Kp, -Kd] on
// the joint diagonal, so the whole closed loop (policy follower, drivers) is exercised.
#pragma once
#include <Eigen/Core>

#include "runtime/io/controller.hpp"

namespace sim::talos {

class HoldController final : public runtime::io::Controller {
 public:
  struct Gains {
    double kp_per_effort = 6.0;   // kp_j = kp_per_effort * effort_j  [N m/rad per N m], capped
    double kd_per_kp = 0.04;      // kd_j = kd_per_kp * kp_j [s]
    double kp_max = 1000.0, kd_max = 50.0;  // the bus config's gain ceilings
  };
  HoldController(const Eigen::VectorXd& q_posture, Gains gains);

  const char* name() const noexcept override { return "hold"; }
  runtime::io::Policy make_policy() const override;
  void reset(const runtime::io::MeasuredState& x0) override;
  runtime::io::ReplanStatus replan(const runtime::io::MeasuredState& x, const runtime::io::ImageFeatures& features,
                                   runtime::io::Policy& out) override;
  runtime::io::ReplanReport last_report() const override { return {}; }  // no solver
  // Gravity/contact compensation torques (nj) at q; allocation-free.
  const Eigen::VectorXd& compensation(const Eigen::VectorXd& q);

 private:
  Eigen::VectorXd posture_, kp_, kd_, g_, tau_, lambda_;
  Eigen::MatrixXd Jc_;  // (12 x nv)
};

}  // namespace sim::talos
