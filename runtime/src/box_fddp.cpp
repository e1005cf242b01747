#include "runtime/fddp.hpp"

namespace runtime {

SolverBoxFDDP::SolverBoxFDDP(std::shared_ptr<ShootingProblem> problem, const SolverOptions& options)
    : SolverFDDP(std::move(problem), options),
      qp_(nu_max_),
      lb_(VectorXd::Zero(nu_max_ + 1)),
      ub_(VectorXd::Zero(nu_max_ + 1)),
      B_(VectorXd::Zero(nu_max_ * ndx_ + 1)),
      Kf_(VectorXd::Zero(nu_max_ * ndx_ + 1)),
      Hinv_(VectorXd::Zero(nu_max_ * nu_max_ + 1)) {}


void SolverBoxFDDP::projectControl(int t, VecRef u) const {
  const ActionModel& m = problem_->runningModel(t);
  if (!m.hasControlLimits()) return;
  u = u.cwiseMax(m.controlLower()).cwiseMin(m.controlUpper());
}

SolverFDDP::GainResult SolverBoxFDDP::computeGains(int t, double& stop_t) {
  const ActionModel& m = problem_->runningModel(t);
  if (!m.hasControlLimits()) return SolverFDDP::computeGains(t, stop_t);
  const int nu = m.nu();
  const auto Quu = QuuView(nu);
  const auto Qxu = QxuView(nu);
  const auto Qu = QuView(t, nu);
  auto k = kView(t, nu);
  auto K = KView(t, nu);
  // Bounds on du around the current controls (which satisfy the limits, so 0 is feasible).
  const ConstVecMap u(us(t).data(), nu);
  auto lb = lb_.head(nu);
  auto ub = ub_.head(nu);
  lb = m.controlLower() - u;
  ub = m.controlUpper() - u;
  // k: the box QP solution, warm-started from the previous k.
  const BoxQPStatus st = qp_.solve(Quu, Qu, lb, ub, k);
  if (st == BoxQPStatus::NotPositiveDefinite) return GainResult::Failed;
  // K: Newton gains on the free subspace, zero rows on the clamped controls.
  K.setZero();
  const int nf = qp_.nFree();
  const int* free = qp_.freeIndices();
  stop_t = 0;
  if (nf > 0) {
    MatMap B(B_.data(), nf, ndx_);
    for (int i = 0; i < nf; ++i) {
      B.row(i) = -Qxu.col(free[i]).transpose();
      stop_t += Qu[free[i]] * Qu[free[i]];
    }
    MatMap Hinv(Hinv_.data(), nf, nf);
    qp_.invertFree(Hinv);
    MatMap Kf(Kf_.data(), nf, ndx_);
    Kf.noalias() = Hinv * B;
    for (int i = 0; i < nf; ++i) K.row(free[i]) = Kf.row(i);
  }
  return GainResult::FreeSubspace;
}

}  // namespace runtime
