#include "runtime/boxqp.hpp"

#include <cmath>

namespace runtime {

namespace {
double quadValue(ConstMatRef H, ConstVecRef q, ConstVecRef x) {
  // 0.5 x^T H x + q^T x without a temporary: sum_ij x_i H_ij x_j
  double v = 0.0;
  const Eigen::Index n = x.size();
  for (Eigen::Index j = 0; j < n; ++j) v += x[j] * (0.5 * H.col(j).dot(x) + q[j]);
  return v;
}
}  // namespace

BoxQP::BoxQP(int n_max, const BoxQPOptions& opt)
    : opt_(opt),
      n_max_(n_max),
      free_idx_(Eigen::VectorXi::Zero(n_max + 1)),
      g_(VectorXd::Zero(n_max + 1)),
      dx_(VectorXd::Zero(n_max + 1)),
      x_try_(VectorXd::Zero(n_max + 1)),
      gf_(VectorXd::Zero(n_max + 1)),
      chol_(VectorXd::Zero(n_max * n_max + 1)),
      linv_(VectorXd::Zero(n_max * n_max + 1)) {}

void BoxQP::computeFreeSet(ConstVecRef x, ConstVecRef lb, ConstVecRef ub) {
  n_free_ = 0;
  const Eigen::Index n = x.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool at_lb = x[i] <= lb[i] + opt_.bound_tol && g_[i] > 0.0;
    const bool at_ub = x[i] >= ub[i] - opt_.bound_tol && g_[i] < 0.0;
    if (!(at_lb || at_ub)) free_idx_[n_free_++] = static_cast<int>(i);
  }
}

bool BoxQP::factorFree(ConstMatRef H) {
  MatMap L(chol_.data(), n_free_, n_free_);
  for (int j = 0; j < n_free_; ++j)
    for (int i = 0; i < n_free_; ++i) L(i, j) = H(free_idx_[i], free_idx_[j]);
  // In-place LLT on the Map: no allocation (the factor overwrites the lower triangle).
  Eigen::LLT<Eigen::Ref<MatrixXd>> llt(L);
  return llt.info() == Eigen::Success;
}

void BoxQP::invertFree(MatRef Hinv) {
  const ConstMatMap L(chol_.data(), n_free_, n_free_);
  MatMap Linv(linv_.data(), n_free_, n_free_);
  Linv.setIdentity();
  L.triangularView<Eigen::Lower>().solveInPlace(Linv);
  Hinv.noalias() = Linv.transpose() * Linv;
}

BoxQPStatus BoxQP::solve(ConstMatRef H, ConstVecRef q, ConstVecRef lb, ConstVecRef ub, VecRef x) {
  const Eigen::Index n = x.size();
  auto g = g_.head(n);
  auto dx = dx_.head(n);
  auto xt = x_try_.head(n);
  x = x.cwiseMax(lb).cwiseMin(ub);
  double value = quadValue(H, q, x);
  BoxQPStatus status = BoxQPStatus::MaxIterations;
  for (iter_ = 0; iter_ < opt_.max_iter; ++iter_) {
    g.noalias() = H * x;
    g += q;
    computeFreeSet(x, lb, ub);
    if (n_free_ == 0) {
      status = BoxQPStatus::Converged;
      break;
    }
    double gmax = 0.0;
    for (int i = 0; i < n_free_; ++i) gmax = std::max(gmax, std::abs(g[free_idx_[i]]));
    if (gmax < opt_.th_grad) {
      status = BoxQPStatus::Converged;
      break;
    }
    if (!factorFree(H)) return BoxQPStatus::NotPositiveDefinite;
    // Newton step on the free subspace, zero on the clamped one.
    auto gf = gf_.head(n_free_);
    for (int i = 0; i < n_free_; ++i) gf[i] = -g[free_idx_[i]];
    solveFree(gf);
    dx.setZero();
    for (int i = 0; i < n_free_; ++i) dx[free_idx_[i]] = gf[i];
    // Projected backtracking line search.
    double step = 1.0;
    bool accepted = false;
    double v_try = value;
    while (step >= opt_.th_step) {
      xt = (x + step * dx).cwiseMax(lb).cwiseMin(ub);
      v_try = quadValue(H, q, xt);
      // Along the projection arc, g.(x(step) - x) < 0 once step is small enough (x(step) is then
      // x + step dx on the free subspace); a long projected step may not be a descent one.
      const double expected = g.dot(xt - x);
      if (expected < 0.0 && (v_try - value) <= opt_.armijo * expected) {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) {
      status = step < opt_.th_step ? BoxQPStatus::LineSearchFailed : BoxQPStatus::Converged;
      break;
    }
    x = xt;
    value = v_try;
  }
  // Free set and factor at the returned point (the gains live on this subspace).
  g.noalias() = H * x;
  g += q;
  computeFreeSet(x, lb, ub);
  if (n_free_ > 0 && !factorFree(H)) return BoxQPStatus::NotPositiveDefinite;
  return status;
}

}  // namespace runtime
