#include "runtime/fddp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace runtime {

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Vxx = 0.5 (Vxx + Vxx^T) without an aliasing temporary.
void symmetrize(MatrixXd& V) {
  const Eigen::Index n = V.rows();
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < j; ++i) {
      const double a = 0.5 * (V(i, j) + V(j, i));
      V(i, j) = a;
      V(j, i) = a;
    }
}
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
  xs_try_.assign(N1, problem_->x0());
  us_.assign(N, VectorXd::Zero(nu_max_ + 1));
  us_try_.assign(N, VectorXd::Zero(nu_max_ + 1));
  fs_.assign(N1, VectorXd::Zero(ndx_));
  dx_.assign(N1, VectorXd::Zero(ndx_));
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
  Y_ = VectorXd::Zero(nu_max_ * ndx_ + 1);
  chol_ = VectorXd::Zero(nu_max_ * nu_max_ + 1);
  W_ = MatrixXd::Zero(ndx_, ndx_);
  {
    const int nv = ndx_ / 2;
    S_ = VectorXd::Zero(ndx_ * nv + 3 * nv * nv + 2 * nv * nz_max + nv + 1);
  }
  xnext_ = VectorXd::Zero(nx_);
  tmp_ndx_ = VectorXd::Zero(ndx_);
  tmp2_ndx_ = VectorXd::Zero(ndx_);
  stats_.assign(static_cast<std::size_t>(std::max(1, opt_.stats_capacity)), IterationStats{});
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

namespace {
void prefetchRange(const double* p, Eigen::Index n) {
  const char* c = reinterpret_cast<const char*>(p);
  const char* end = c + n * static_cast<Eigen::Index>(sizeof(double));
  for (; c < end; c += 64) __builtin_prefetch(c, 0, 2);
}
void prefetchDerivatives(const ActionData& d) {
  const auto L = d.Lzz();
  prefetchRange(L.data(), L.size());
  if (d.structured) {
    const auto D = d.D();
    prefetchRange(D.data(), D.size());
  } else {
    const auto F = d.Fxu();
    prefetchRange(F.data(), F.size());
  }
}

// Copies the upper triangle of a square matrix onto its lower triangle, in 8 x 8 tiles so that
// the strided reads stay in a few cache lines.
template <class M>
void mirrorUpper(M&& A) {
  constexpr Eigen::Index B = 8;
  const Eigen::Index n = A.rows();
  for (Eigen::Index j0 = 0; j0 < n; j0 += B) {
    const Eigen::Index j1 = std::min(j0 + B, n);
    for (Eigen::Index i0 = j0; i0 < n; i0 += B) {
      const Eigen::Index i1 = std::min(i0 + B, n);
      for (Eigen::Index j = j0; j < j1; ++j)
        for (Eigen::Index i = std::max(i0, j + 1); i < i1; ++i) A(i, j) = A(j, i);
    }
  }
}
}  // namespace

SolverFDDP::GainResult SolverFDDP::computeGains(int t, double& stop_t) {
  const int nu = problem_->nu(t);
  const auto Quu = QuuView(nu);
  const auto Qxu = QxuView(nu);
  const auto Qu = QuView(t, nu);
  auto k = kView(t, nu);
  auto K = KView(t, nu);
  // U^T U = Quu, factored in place in a copy (Quu itself is needed for Quu k afterwards).
  MatMap U(chol_.data(), nu, nu);
  U = Quu;
  Eigen::LLT<Eigen::Ref<MatrixXd>, Eigen::Upper> llt(U);
  if (llt.info() != Eigen::Success) return GainResult::Failed;
  // Explicit Quu^-1 = U^-1 U^-T (nu^3 / 2, into U's storage): K and k are then one GEMM each,
  // where triangular solves with ndx right-hand sides run several times slower at these sizes.
  MatMap Uinv(Uinv_.data(), nu, nu);
  Uinv.setIdentity();
  U.triangularView<Eigen::Upper>().solveInPlace(Uinv);
  MatMap Quu_inv(chol_.data(), nu, nu);
  Quu_inv.noalias() = Uinv * Uinv.transpose();
  K.noalias() = -Quu_inv * Qxu.transpose();
  k.noalias() = -Quu_inv * Qu;
  stop_t = Qu.squaredNorm();
  return GainResult::Exact;
}

// Q (upper triangle) and Qz of a node whose [Fx Fu] = E + G D (see ActionData::structured):
//   E = [[Jq, 0, 0]; 0] (ndx x nz), G = [dt Jw; I] (ndx x nv), so with V = Vxx':
//   F^T V F = E^T V E + E^T (V G) D + (E^T (V G) D)^T + D^T (G^T V G) D,
//   F^T Vx  = E^T Vx + D^T (G^T Vx).
// Jq and Jw are identity but for their nb x nb leading blocks, so everything but the products
// with D ([M; H] D and D^T (M D)) costs O(nv^2 nb): ~0.53 M multiply-adds per node at TALOS sizes
// instead of 1.07 M.
void SolverFDDP::structuredQ(const ActionData& d, const MatrixXd& V, const VectorXd& Vx, int nu) {
  const int nv = ndx_ / 2, nz = ndx_ + nu, nb = d.nb;
  const double dt = d.dt;
  const auto D = d.D();
  const auto Aq = d.Aq();
  const auto Aw = d.Aw();
  double* w = S_.data();
  MatMap VG(w, ndx_, nv);            // V G
  w += ndx_ * nv;
  MatMap MH(w, 2 * nv, nv);          // [M; H]: M = G^T V G, H = Jq^T (V G)_top = E^T V G (its nonzero rows)
  w += 2 * nv * nv;
  MatMap T(w, nv, nv);               // Jq^T V11 Jq
  w += nv * nv;
  MatMap P(w, 2 * nv, nz);           // [M D; H D]
  w += 2 * nv * nz;
  VecMap g(w, nv);                   // G^T Vx
  auto M = MH.topRows(nv);
  auto H = MH.bottomRows(nv);
  // VG = dt V[:, :nv] Jw + V[:, nv:]
  VG = V.rightCols(nv);
  VG.rightCols(nv - nb) += dt * V.middleCols(nb, nv - nb);
  if (nb > 0) VG.leftCols(nb).noalias() += dt * V.leftCols(nb) * Aw;
  // M = dt Jw^T VG[:nv] + VG[nv:]
  M = VG.bottomRows(nv);
  M.bottomRows(nv - nb) += dt * VG.middleRows(nb, nv - nb);
  if (nb > 0) M.topRows(nb).noalias() += dt * Aw.transpose() * VG.topRows(nb);
  H = VG.topRows(nv);
  if (nb > 0) H.topRows(nb).noalias() = Aq.transpose() * VG.topRows(nb);
  // Both products with D in one GEMM (one packing of D, a taller and faster kernel).
  P.noalias() = MH * D;
  // Q = Lzz + D^T M D (upper), + E^T V G D in the first nv rows and its transpose (upper part:
  // the leading nv x nv block)
  MatMap Q(Q_.data(), nz, nz);
  Q = d.Lzz();
  Q.triangularView<Eigen::Upper>() += D.transpose() * P.topRows(nv);
  Q.topRows(nv) += P.bottomRows(nv);
  Q.topLeftCorner(nv, nv) += P.bottomLeftCorner(nv, nv).transpose();
  // + E^T V E = Jq^T V11 Jq in the leading block
  T = V.topLeftCorner(nv, nv);
  if (nb > 0) {
    M.leftCols(nb).noalias() = T.leftCols(nb) * Aq;  // M is free again
    T.leftCols(nb) = M.leftCols(nb);
    M.topRows(nb).noalias() = Aq.transpose() * T.topRows(nb);
    T.topRows(nb) = M.topRows(nb);
  }
  Q.topLeftCorner(nv, nv) += T;
  // Qz = Lz + E^T Vx + D^T (G^T Vx)
  VecMap Qz(Qz_.data(), nz);
  g = Vx.tail(nv);
  g.tail(nv - nb) += dt * Vx.segment(nb, nv - nb);
  if (nb > 0) g.head(nb).noalias() += dt * Aw.transpose() * Vx.head(nb);
  Qz = d.Lz();
  Qz.noalias() += D.transpose() * g;
  Qz.segment(nb, nv - nb) += Vx.segment(nb, nv - nb);
  if (nb > 0) Qz.head(nb).noalias() += Aq.transpose() * Vx.head(nb);
}

bool SolverFDDP::backwardPass() {
  const int T = problem_->T();
  const ActionData& dT = problem_->terminalData();
  Vxx_[T] = dT.Lxx();
  Vx_[T] = dT.Lx();
  Vxx_[T].diagonal().array() += reg_;
  if (!is_feasible_) Vx_[T].noalias() += Vxx_[T] * fs_[T];
  stop_ = 0;
  for (int t = T - 1; t >= 0; --t) {
    const ActionData& d = problem_->runningData(t);
    const int nu = problem_->nu(t);
    const int nz = ndx_ + nu;
    const MatrixXd& Vxx_p = Vxx_[t + 1];
    const VectorXd& Vx_p = Vx_[t + 1];
    VectorXd& Vx = Vx_[t];
    MatrixXd& Vxx = Vxx_[t];
    // The previous node's derivatives were written long ago by calcDiff and are out of cache by
    // now; fetch them into L2 while this node's products run (~100 KB-200 KB at TALOS sizes).
    if (t > 0) prefetchDerivatives(problem_->runningData(t - 1));
    // Q-function of node t in z = (dx, du): Q = Lzz + F^T Vxx' F (upper triangle), Qz = Lz + F^T Vx'.
    MatMap Q(Q_.data(), nz, nz);
    VecMap Qz(Qz_.data(), nz);
    if (d.structured) {
      structuredQ(d, Vxx_p, Vx_p, nu);
    } else {
      const auto F = d.Fxu();
      MatMap Z(Z_.data(), ndx_, nz);
      Z.noalias() = Vxx_p * F;
      Q = d.Lzz();
      Q.triangularView<Eigen::Upper>() += F.transpose() * Z;  // the lower triangle stays stale
      Qz = d.Lz();
      Qz.noalias() += F.transpose() * Vx_p;
    }
    Vx = Qz.head(ndx_);
    Vxx = QxxView(nu);  // upper triangle valid
    if (nu > 0) {
      auto Qu = QuView(t, nu);
      Qu = Qz.tail(nu);
      Q.diagonal().tail(nu).array() += reg_;
      mirrorUpper(QuuView(nu));  // full Quu (nu^2 / 2 copies) for the gains and Quu k
      double stop_t = 0;
      const GainResult g = computeGains(t, stop_t);
      if (g == GainResult::Failed) return false;
      stop_ += stop_t;
      const auto Quu = QuuView(nu);
      const auto Qxu = QxuView(nu);
      const auto k = kView(t, nu);
      const auto K = KView(t, nu);
      VecMap Quuk(Quuk_[t].data(), nu);
      Quuk.noalias() = Quu * k;
      if (g == GainResult::Exact) {
        // Vx = Qx + K^T Qu, Vxx = Qxx - Qxu Quu^-1 Qux = Qxx + Qxu K (upper, then mirrored).
        Vx.noalias() += K.transpose() * Qu;
        Vxx.triangularView<Eigen::Upper>() += Qxu * K;
        mirrorUpper(Vxx);
      } else {
        // Any (k, K): Vx = Qx + K^T Qu + Qxu k + K^T Quu k,
        //             Vxx = Qxx + Qxu K + (Qxu K)^T + K^T Quu K.
        mirrorUpper(Vxx);
        Vx.noalias() += K.transpose() * Qu;
        Vx.noalias() += Qxu * k;
        Vx.noalias() += K.transpose() * Quuk;
        W_.noalias() = Qxu * K;
        Vxx += W_;
        Vxx += W_.transpose();
        MatMap QuuK(Y_.data(), nu, ndx_);
        QuuK.noalias() = Quu * K;
        Vxx.noalias() += K.transpose() * QuuK;
        symmetrize(Vxx);
      }
    } else {
      mirrorUpper(Vxx);
    }
    Vxx.diagonal().array() += reg_;
    if (!is_feasible_) Vx.noalias() += Vxx * fs_[t];
    if (!Vx.allFinite() || !std::isfinite(Vxx(0, 0))) return false;
  }
  return true;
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

void SolverFDDP::expectedImprovement(double& d1, double& d2) {
  double dv = 0;
  if (!is_feasible_) {
    const StateSpace& st = problem_->state();
    const int T = problem_->T();
    for (int t = 0; t <= T; ++t) {
      st.difference(xs_try_[t], xs_[t], tmp2_ndx_);  // xs (-) xs_try
      tmp_ndx_.noalias() = Vxx_[t] * tmp2_ndx_;
      dv -= fs_[t].dot(tmp_ndx_);
    }
  }
  d1 = dg_ + dv;
  d2 = dq_ - 2 * dv;
}

bool SolverFDDP::forwardPass(double alpha) {
  const int T = problem_->T();
  const StateSpace& st = problem_->state();
  const bool closes_gaps = is_feasible_ || alpha == 1.0;
  cost_try_ = 0;
  xnext_ = problem_->x0();
  for (int t = 0; t < T; ++t) {
    const int nu = problem_->nu(t);
    if (closes_gaps) {
      xs_try_[t] = xnext_;
    } else {
      tmp_ndx_ = (alpha - 1.0) * fs_[t];
      st.integrate(xnext_, tmp_ndx_, xs_try_[t]);
    }
    st.difference(xs_[t], xs_try_[t], dx_[t]);
    auto u = us_try_[t].head(nu);
    u = us_[t].head(nu) + alpha * ConstVecMap(k_[t].data(), nu);
    u.noalias() += ConstMatMap(K_[t].data(), nu, ndx_) * dx_[t];
    projectControl(t, u);
    ActionData& d = problem_->runningData(t);
    problem_->runningModel(t).calc(d, xs_try_[t], u);
    cost_try_ += d.cost;
    if (!std::isfinite(cost_try_) || !d.xnext.allFinite()) return false;
    xnext_ = d.xnext;
  }
  if (closes_gaps) {
    xs_try_[T] = xnext_;
  } else {
    tmp_ndx_ = (alpha - 1.0) * fs_[T];
    st.integrate(xnext_, tmp_ndx_, xs_try_[T]);
  }
  ActionData& dT = problem_->terminalData();
  problem_->terminalModel().calc(dT, xs_try_[T], u_empty_);
  cost_try_ += dT.cost;
  return std::isfinite(cost_try_);
}

SolveResult SolverFDDP::solve(int max_iter, Clock::time_point deadline) {
  const auto t_start = Clock::now();
  SolveResult res;
  n_stats_ = 0;
  reg_ = opt_.reg_keep ? std::min(std::max(reg_, opt_.reg_min), opt_.reg_max) : opt_.reg_init;
  // What the next iteration must evaluate: everything at the start (the data holds nothing valid
  // for (xs, us)), calcDiff only after an accepted step (its trial calc is the last one run),
  // nothing after a rejected step (derivatives and gaps at xs are still valid).
  bool need_eval = true;
  EvalMode eval = EvalMode::CalcDiff;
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
    // Derivatives at the current iterate (skipped after a rejected step: they are still valid).
    const auto t0 = Clock::now();
    if (need_eval) {
      const double c = problem_->evaluate(xs_, us_, pool_, eval);
      if (eval == EvalMode::CalcDiff) cost_ = c;
      if (!std::isfinite(c)) return finish(SolverStatus::NumericalFailure);
      computeGaps();
      if (!is_feasible_ && gap_ <= opt_.th_gaptol) is_feasible_ = true;
    }
    const auto t1 = Clock::now();
    s.t_calc_diff = seconds(t0, t1);
    s.cost = cost_;
    s.gap = gap_;
    // Backward pass, raising the regularisation until Quu is positive definite.
    for (;;) {
      ++s.backward_attempts;
      if (backwardPass()) break;
      if (reg_ >= opt_.reg_max) {
        s.t_backward = seconds(t1, Clock::now());
        return finish(SolverStatus::RegularizationLimit);
      }
      increaseRegularization();
    }
    const auto t2 = Clock::now();
    s.t_backward = seconds(t1, t2);
    s.stop = stop_;
    s.reg = reg_;
    if (is_feasible_ && stop_ < opt_.th_stop) return finish(SolverStatus::Converged);
    if (iter >= max_iter) return finish(SolverStatus::MaxIterations);
    if (t2 >= deadline) return finish(SolverStatus::DeadlineReached);
    res.iterations = iter + 1;
    // Line search.
    updateExpectedImprovement();
    double alpha = 1.0;
    bool accepted = false;
    for (int a = 0; a < opt_.n_alphas; ++a, alpha *= 0.5) {
      ++s.line_search_trials;
      if (!forwardPass(alpha)) continue;
      const double dV = cost_ - cost_try_;
      double d1 = 0, d2 = 0;
      expectedImprovement(d1, d2);
      const double dV_exp = alpha * (d1 + 0.5 * alpha * d2);
      s.dV = dV;
      s.dV_exp = dV_exp;
      const bool ok = dV_exp >= 0 ? (d1 < opt_.th_grad || dV > opt_.th_acceptstep * dV_exp)
                                  : (d1 < opt_.th_grad || dV < opt_.th_acceptnegstep * dV_exp);
      if (ok) {
        accepted = true;
        break;
      }
    }
    if (accepted) {
      std::swap(xs_, xs_try_);  // swaps the vectors' buffers: no copy, no allocation
      std::swap(us_, us_try_);
      is_feasible_ = is_feasible_ || alpha == 1.0;
      cost_ = cost_try_;
      need_eval = true;
      eval = EvalMode::DiffOnly;
      s.accepted = true;
      s.alpha = alpha;
    } else {
      need_eval = false;
    }
    const auto t3 = Clock::now();
    s.t_forward = seconds(t2, t3);
    if (accepted && alpha > opt_.th_stepdec) decreaseRegularization();
    if (!accepted || alpha <= opt_.th_stepinc) {
      if (reg_ >= opt_.reg_max) return finish(SolverStatus::RegularizationLimit);
      increaseRegularization();
    }
    if (!opt_.final_backward && iter + 1 >= max_iter) return finish(SolverStatus::MaxIterations);
  }
}

}  // namespace runtime
