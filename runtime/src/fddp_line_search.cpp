// SolverFDDP's line search: the forward passes (rollouts of the feedback policy for a step
// alpha) and FDDP's expected improvement and acceptance test.
#include <algorithm>
#include <cmath>

#include "runtime/fddp.hpp"

namespace runtime {

bool acceptsStep(const SolverOptions& o, double dV, double dV_exp, double d1) {
  if (dV_exp >= 0) return std::abs(d1) < o.th_grad || dV > o.th_acceptstep * dV_exp;
  return dV > o.th_acceptnegstep * dV_exp;
}

void SolverFDDP::updateExpectedImprovement() {
  const int T = problem_->T();
  dg_ = 0;
  dq_ = 0;
  if (!is_feasible_) {
    dg_ -= Vx_[T].dot(fs_[T]);
    tmp_ndx_.noalias() = Vxx_[T] * fs_[T];
    dq_ += fs_[T].dot(tmp_ndx_);
  }
  for (int t = 0; t < T; ++t) {
    const int nu = problem_->nu(t);
    if (nu > 0) {
      const ConstVecMap Qu(Qu_[t].data(), nu), k(k_[t].data(), nu), Quuk(Quuk_[t].data(), nu);
      dg_ -= Qu.dot(k);    // k = -Quu^-1 Qu: -Qu.k >= 0
      dq_ -= k.dot(Quuk);
    }
    if (!is_feasible_) {
      dg_ -= Vx_[t].dot(fs_[t]);
      tmp_ndx_.noalias() = Vxx_[t] * fs_[t];
      dq_ += fs_[t].dot(tmp_ndx_);
    }
  }
}

void SolverFDDP::expectedImprovement(Trial& tr) const {
  double dv = 0;
  if (!is_feasible_) {
    const StateSpace& st = problem_->state();
    const int T = problem_->T();
    for (int t = 0; t <= T; ++t) {
      st.difference(tr.xs[t], xs_[t], tr.tmp2);  // xs (-) xs_try
      tr.tmp.noalias() = Vxx_[t] * tr.tmp2;
      dv -= fs_[t].dot(tr.tmp);
    }
  }
  tr.d1 = dg_ + dv;
  tr.d2 = dq_ - 2 * dv;
}

bool SolverFDDP::forwardPass(Trial& tr, bool spare) {
  const int T = problem_->T();
  const StateSpace& st = problem_->state();
  const double alpha = tr.alpha;
  const bool closes_gaps = is_feasible_ || alpha == 1.0;
  tr.cost = 0;
  tr.xnext = problem_->x0();
  for (int t = 0; t <= T; ++t) {
    if (closes_gaps) {
      tr.xs[t] = tr.xnext;
    } else {
      tr.tmp = (alpha - 1.0) * fs_[t];
      st.integrate(tr.xnext, tr.tmp, tr.xs[t]);
    }
    if (t == T) break;
    const int nu = problem_->nu(t);
    st.difference(xs_[t], tr.xs[t], tr.dx[t]);
    auto u = tr.us[t].head(nu);
    u = us_[t].head(nu) + alpha * ConstVecMap(k_[t].data(), nu);
    u.noalias() += ConstMatMap(K_[t].data(), nu, ndx_) * tr.dx[t];
    projectControl(t, u);
    const ActionData& d = problem_->calc(t, tr.xs[t], u, spare);
    tr.cost += d.cost;
    if (!std::isfinite(tr.cost) || !d.xnext.allFinite()) return false;
    tr.xnext = d.xnext;
  }
  tr.cost += problem_->calc(T, tr.xs[T], u_empty_, spare).cost;
  return std::isfinite(tr.cost);
}

SolverFDDP::Trial* SolverFDDP::lineSearch(IterationStats& s) {
  updateExpectedImprovement();
  // Alphas in pairs on two threads, the second of a pair on the problem's spare data; the first
  // acceptable one in the order 1, 1/2, 1/4... wins, as with one thread.
  const int width = pool_.threads() > 1 && problem_->hasSpareData() ? 2 : 1;
  auto trial = [&](int i) {
    Trial& tr = trials_[i];
    tr.finite = forwardPass(tr, i == 1);
    if (tr.finite) expectedImprovement(tr);
  };
  double alpha = 1.0;
  for (int a = 0; a < opt_.n_alphas; a += width) {
    const int n = std::min(width, opt_.n_alphas - a);
    for (int i = 0; i < n; ++i, alpha *= 0.5) trials_[i].alpha = alpha;
    pool_.parallelFor(n, trial);
    for (int i = 0; i < n; ++i) {
      Trial& tr = trials_[i];
      ++s.line_search_trials;
      if (!tr.finite) continue;
      const double dV = cost_ - tr.cost;
      const double dV_exp = tr.alpha * (tr.d1 + 0.5 * tr.alpha * tr.d2);
      s.dV = dV;
      s.dV_exp = dV_exp;
      if (acceptsStep(opt_, dV, dV_exp, tr.d1)) return &tr;
    }
  }
  return nullptr;
}

}  // namespace runtime
