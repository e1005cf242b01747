#include "runtime/fddp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace runtime {

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
}  // namespace

const char* toString(SolverStatus s) {
  switch (s) {
    case SolverStatus::Ok: return "Ok";
    case SolverStatus::Converged: return "Converged";
    case SolverStatus::MaxIterations: return "MaxIterations";
    case SolverStatus::DeadlineReached: return "DeadlineReached";
    case SolverStatus::RegularizationLimit: return "RegularizationLimit";
    case SolverStatus::NumericalFailure: return "NumericalFailure";
    case SolverStatus::InvalidArgument: return "InvalidArgument";
  }
  return "?";
}

SolverFDDP::SolverFDDP(std::shared_ptr<ShootingProblem> problem, const SolverOptions& options)
    : problem_(std::move(problem)), opt_(options), pool_(std::max(1, options.threads)) {
  if (!problem_) throw std::invalid_argument("SolverFDDP: null problem");
  nx_ = problem_->nx();
  ndx_ = problem_->ndx();
  nu_max_ = problem_->nuMax();
  T_max_ = problem_->TMax();
  const auto N1 = static_cast<std::size_t>(T_max_ + 1);
  const auto N = static_cast<std::size_t>(T_max_);
  xs_.assign(N1, problem_->x0());
  us_.assign(N, VectorXd::Zero(nu_max_ + 1));
  fs_.assign(N1, VectorXd::Zero(ndx_));
  Vx_.assign(N1, VectorXd::Zero(ndx_));
  Vxx_.assign(N1, MatrixXd::Zero(ndx_, ndx_));
  Qu_.assign(N, VectorXd::Zero(nu_max_ + 1));
  k_.assign(N, VectorXd::Zero(nu_max_ + 1));
  Quuk_.assign(N, VectorXd::Zero(nu_max_ + 1));
  K_.assign(N, VectorXd::Zero(nu_max_ * ndx_ + 1));
  const int nz_max = ndx_ + nu_max_;
  Z_ = VectorXd::Zero(ndx_ * nz_max);
  Q_ = VectorXd::Zero(nz_max * nz_max);
  Qz_ = VectorXd::Zero(nz_max);
  Uinv_ = VectorXd::Zero(nu_max_ * nu_max_ + 1);
  chol_ = VectorXd::Zero(nu_max_ * nu_max_ + 1);
  {
    const int nv = ndx_ / 2;
    S_ = VectorXd::Zero(ndx_ * nv + 3 * nv * nv + 2 * nv * nz_max + nv + 1);
  }
  tmp_ndx_ = VectorXd::Zero(ndx_);
  for (Trial& tr : trials_) {
    tr.xs.assign(N1, problem_->x0());
    tr.us.assign(N, VectorXd::Zero(nu_max_ + 1));
    tr.dx.assign(N1, VectorXd::Zero(ndx_));
    tr.xnext = VectorXd::Zero(nx_);
    tr.tmp = VectorXd::Zero(ndx_);
    tr.tmp2 = VectorXd::Zero(ndx_);
  }
  stats_.assign(static_cast<std::size_t>(std::max(1, opt_.stats_capacity)), IterationStats{});
  ready_ = std::make_unique<std::atomic<int>[]>(N1);
  for (std::size_t t = 0; t < N1; ++t) ready_[t].store(0, std::memory_order_relaxed);
  reg_ = opt_.reg_init;
}

SolverStatus SolverFDDP::setCandidate(const std::vector<VectorXd>& xs, const std::vector<VectorXd>& us,
                                      bool is_feasible) {
  const int T = problem_->T();
  if (!xs.empty() && static_cast<int>(xs.size()) != T + 1) return SolverStatus::InvalidArgument;
  if (!us.empty() && static_cast<int>(us.size()) != T) return SolverStatus::InvalidArgument;
  for (const auto& x : xs)
    if (x.size() != nx_) return SolverStatus::InvalidArgument;
  for (int t = 0; t < static_cast<int>(us.size()); ++t)
    if (us[t].size() != problem_->nu(t)) return SolverStatus::InvalidArgument;
  for (int t = 0; t <= T; ++t) xs_[t] = xs.empty() ? problem_->x0() : xs[t];
  for (int t = 0; t < T; ++t) {
    const int nu = problem_->nu(t);
    if (us.empty())
      us_[t].head(nu).setZero();
    else
      us_[t].head(nu) = us[t];
    projectControl(t, us_[t].head(nu));
  }
  is_feasible_ = is_feasible;
  return SolverStatus::Ok;
}

SolverStatus SolverFDDP::rollout() {
  const int T = problem_->T();
  xs_[0] = problem_->x0();
  for (int t = 0; t < T; ++t) {
    const int nu = problem_->nu(t);
    projectControl(t, us_[t].head(nu));
    ActionData& d = problem_->runningData(t);
    problem_->runningModel(t).calc(d, xs_[t], us_[t].head(nu));
    if (!d.xnext.allFinite()) return SolverStatus::NumericalFailure;
    xs_[t + 1] = d.xnext;
  }
  is_feasible_ = true;
  return SolverStatus::Ok;
}

void SolverFDDP::shift(int n) {
  const int T = problem_->T();
  if (n <= 0) return;
  n = std::min(n, T);
  std::rotate(xs_.begin(), xs_.begin() + n, xs_.begin() + T + 1);
  std::rotate(us_.begin(), us_.begin() + n, us_.begin() + T);
  std::rotate(k_.begin(), k_.begin() + n, k_.begin() + T);
  std::rotate(K_.begin(), K_.begin() + n, K_.begin() + T);
  for (int t = T + 1 - n; t <= T; ++t) xs_[t] = xs_[T - n];
  for (int t = T - n; t < T; ++t) {
    us_[t] = us_[T - n - 1 >= 0 ? T - n - 1 : 0];
    k_[t].setZero();
    K_[t].setZero();
  }
  is_feasible_ = false;
}

void SolverFDDP::increaseRegularization() {
  const double floor = opt_.reg_min > 0 ? opt_.reg_min : 1e-9;
  reg_ = std::min(std::max(reg_ * opt_.reg_increase, floor), opt_.reg_max);
}

void SolverFDDP::decreaseRegularization() { reg_ = std::max(reg_ / opt_.reg_decrease, opt_.reg_min); }

void SolverFDDP::computeGaps() {
  const int T = problem_->T();
  gap_ = 0;
  if (is_feasible_) {
    for (int t = 0; t <= T; ++t) fs_[t].setZero();
    return;
  }
  const StateSpace& st = problem_->state();
  st.difference(xs_[0], problem_->x0(), fs_[0]);
  gap_ = fs_[0].lpNorm<Eigen::Infinity>();
  for (int t = 0; t < T; ++t) {
    st.difference(xs_[t + 1], problem_->runningData(t).xnext, fs_[t + 1]);
    gap_ = std::max(gap_, fs_[t + 1].lpNorm<Eigen::Infinity>());
  }
}

// Derivatives at the current iterate (nothing after a rejected step: they are still valid). On
// two threads or more calcDiff overlaps the first backward pass (diffAndBackward), after calc if
// the data does not hold it (the gaps, which the backward pass reads, need every node's xnext).
// A single thread evaluates every node first: interleaving calcDiff with the backward steps on
// one core thrashes its caches (+1.6 ms per TALOS iteration).
bool SolverFDDP::evaluateIterate(const EvalNeed& need, IterationStats& s, bool& backward_ok) {
  const auto t0 = Clock::now();
  const bool overlap = pool_.threads() > 1;
  double t_steps = 0;  // of diffAndBackward, in backward steps
  backward_ok = false;
  if (need.any) {
    if (!overlap || need.mode == EvalMode::CalcDiff) {
      const double c = problem_->evaluate(xs_, us_, pool_, overlap ? EvalMode::Calc : need.mode);
      if (need.mode == EvalMode::CalcDiff) cost_ = c;
      if (!std::isfinite(c)) return false;
    }
    computeGaps();
    if (!is_feasible_ && gap_ <= opt_.th_gaptol) is_feasible_ = true;
    if (overlap) {
      ++s.backward_attempts;
      backward_ok = diffAndBackward(t_steps);
    }
  }
  s.t_calc_diff = seconds(t0, Clock::now()) - t_steps;
  s.t_backward = t_steps;
  return true;
}

bool SolverFDDP::factorBackward(IterationStats& s, bool ok) {
  const auto t1 = Clock::now();
  if (s.backward_attempts == 0) {
    ++s.backward_attempts;
    ok = backwardPass();
  }
  while (!ok && reg_ < opt_.reg_max) {
    increaseRegularization();
    ++s.backward_attempts;
    ok = backwardPass();
  }
  s.t_backward += seconds(t1, Clock::now());
  return ok;
}

void SolverFDDP::adoptStep(Trial* step, IterationStats& s, EvalNeed& need) {
  if (!step) {
    need.any = false;
    return;
  }
  std::swap(xs_, step->xs);  // swaps the vectors' buffers: no copy, no allocation
  std::swap(us_, step->us);
  is_feasible_ = is_feasible_ || step->alpha == 1.0;
  cost_ = step->cost;
  need.any = true;
  // A trial on the spare data leaves the nodes' data holding another trial's calc.
  need.mode = step == &trials_[0] ? EvalMode::DiffOnly : EvalMode::CalcDiff;
  s.accepted = true;
  s.alpha = step->alpha;
}

SolveResult SolverFDDP::solve(int max_iter, Clock::time_point deadline) {
  const auto t_start = Clock::now();
  SolveResult res;
  n_stats_ = 0;
  reg_ = opt_.reg_keep ? std::min(std::max(reg_, opt_.reg_min), opt_.reg_max) : opt_.reg_init;
  EvalNeed need;  // everything at the start: the data holds nothing valid for (xs, us)
  auto finish = [&](SolverStatus s) {
    res.status = s;
    res.cost = cost_;
    res.stop = stop_;
    res.gap = gap_;
    res.feasible = is_feasible_;
    res.t_total = seconds(t_start, Clock::now());
    return res;
  };
  for (int iter = 0;; ++iter) {
    IterationStats& s = stats_[static_cast<std::size_t>(std::min(iter, static_cast<int>(stats_.size()) - 1))];
    s = IterationStats{};
    n_stats_ = std::min(iter + 1, static_cast<int>(stats_.size()));
    bool backward_ok = false;
    if (!evaluateIterate(need, s, backward_ok)) return finish(SolverStatus::NumericalFailure);
    s.cost = cost_;
    s.gap = gap_;
    if (!factorBackward(s, backward_ok)) return finish(SolverStatus::RegularizationLimit);
    const auto t2 = Clock::now();
    s.stop = stop_;
    s.reg = reg_;
    if (is_feasible_ && stop_ < opt_.th_stop) return finish(SolverStatus::Converged);
    if (iter >= max_iter) return finish(SolverStatus::MaxIterations);
    if (t2 >= deadline) return finish(SolverStatus::DeadlineReached);
    res.iterations = iter + 1;
    Trial* const step = lineSearch(s);
    adoptStep(step, s, need);
    s.t_forward = seconds(t2, Clock::now());
    if (step && s.alpha > opt_.th_stepdec) decreaseRegularization();
    if (!step || s.alpha <= opt_.th_stepinc) {
      if (reg_ >= opt_.reg_max) return finish(SolverStatus::RegularizationLimit);
      increaseRegularization();
    }
    if (!opt_.final_backward && iter + 1 >= max_iter) return finish(SolverStatus::MaxIterations);
  }
}

}  // namespace runtime
