#include "sim/hold_controller.hpp"

#include <Eigen/Cholesky>
#include <algorithm>

#include "sim/talos_model.hpp"

namespace sim::talos {

namespace rt = robots::talos;
using FeetSet = rt::contact_set::feet_2x6d;

HoldController::HoldController(const Eigen::VectorXd& q_posture, Gains gains)
    : posture_(q_posture), kp_(nj), kd_(nj), g_(nv), tau_(nj), lambda_(FeetSet::nc), Jc_(FeetSet::nc, nv) {
  for (int j = 0; j < nj; ++j) {
    kp_[j] = std::min(gains.kp_max, gains.kp_per_effort * rt::effort_limit[size_t(j)]);
    kd_[j] = std::min(gains.kd_max, gains.kd_per_kp * kp_[j]);
  }
}

runtime::io::Policy HoldController::make_policy() const { return runtime::io::Policy(nq, nv, nj, 1); }

void HoldController::reset(const runtime::io::MeasuredState&) {}

const Eigen::VectorXd& HoldController::compensation(const Eigen::VectorXd& q) {
  rt::gravity(q.data(), g_.data());
  rt::contact_jacobian_feet_2x6d(q.data(), Jc_.data());
  // Base rows: Jb^T lambda = g_base with Jb = Jc(:, 0:6); min-norm lambda = Jb (Jb^T Jb)^-1 g_base.
  const Eigen::Matrix<double, 6, 6> G = Jc_.leftCols<6>().transpose() * Jc_.leftCols<6>();
  const Eigen::Matrix<double, 6, 1> y = G.ldlt().solve(g_.head<6>());
  lambda_.noalias() = Jc_.leftCols<6>() * y;
  tau_ = g_.tail(nj);
  tau_.noalias() -= Jc_.rightCols(nj).transpose() * lambda_;
  return tau_;
}

runtime::io::ReplanStatus HoldController::replan(const runtime::io::MeasuredState& x, const runtime::io::ImageFeatures&,
                                                 runtime::io::Policy& out) {
  out.n_knots = 1;
  out.state_stamp = x.t;
  out.t[0] = x.t;
  out.q.col(0) = x.q;
  out.q.col(0).tail(nj) = posture_.tail(nj);  // the base is not actuated: its deviation has no gain
  out.v.col(0).setZero();
  out.u.col(0) = compensation(x.q);
  Eigen::MatrixXd& K = out.K[0];
  K.setZero();
  for (int j = 0; j < nj; ++j) {
    K(j, 6 + j) = -kp_[j];
    K(j, nv + 6 + j) = -kd_[j];
  }
  return runtime::io::ReplanStatus::kOk;
}

}  // namespace sim::talos
