// SolverFDDP's backward pass: each node's Q-function (structured or dense) and Riccati gains.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "runtime/fddp.hpp"

namespace runtime {

namespace {
void prefetchRange(const double* p, Eigen::Index n) {
  const char* c = reinterpret_cast<const char*>(p);
  const char* end = c + n * static_cast<Eigen::Index>(sizeof(double));
  for (; c < end; c += 64) __builtin_prefetch(c, 0, 2);
}

// f(i, j, bit, row, col, rows, cols) for the upper blocks (i <= j) of Lzz in z = (dq, dv, du).
template <class F>
void forEachLzzBlock(int nv, int nu, F&& f) {
  const int start[3] = {0, nv, 2 * nv}, size[3] = {nv, nv, nu};
  for (int i = 0, bit = 1; i < 3; ++i)
    for (int j = i; j < 3; ++j, bit <<= 1)
      f(i, j, static_cast<unsigned>(bit), start[i], start[j], size[i], size[j]);
}

// The derivatives the backward step reads: for a structured node the Lzz blocks of lzz_blocks
// (upper triangle) and D.
void prefetchDerivatives(const ActionData& d) {
  const auto L = d.Lzz();
  if (d.structured) {
    forEachLzzBlock(d.ndx() / 2, d.nu(), [&](int i, int j, unsigned bit, int r, int c, int rows, int cols) {
      if (!(d.lzz_blocks & bit)) return;
      for (int k = 0; k < cols; ++k) prefetchRange(L.col(c + k).data() + r, i == j ? k + 1 : rows);
    });
    const auto D = d.D();
    prefetchRange(D.data(), D.size());
  } else {
    prefetchRange(L.data(), L.size());
    const auto F = d.Fxu();
    prefetchRange(F.data(), F.size());
  }
}

// Q = Lzz on the upper triangle (Q's lower one is never read) of a structured node, reading only
// the blocks of d.lzz_blocks and zeroing the others.
void copyLzz(const ActionData& d, MatMap& Q) {
  const auto L = d.Lzz();
  forEachLzzBlock(d.ndx() / 2, d.nu(), [&](int i, int j, unsigned bit, int r, int c, int rows, int cols) {
    auto B = Q.block(r, c, rows, cols);
    if (!(d.lzz_blocks & bit))
      B.setZero();
    else if (i == j)
      B.triangularView<Eigen::Upper>() = L.block(r, c, rows, cols);
    else
      B = L.block(r, c, rows, cols);
  });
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
  copyLzz(d, Q);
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

void SolverFDDP::backwardTerminal() {
  const int T = problem_->T();
  const ActionData& dT = problem_->terminalData();
  Vxx_[T] = dT.Lxx();
  Vx_[T] = dT.Lx();
  Vxx_[T].diagonal().array() += reg_;
  if (!is_feasible_) Vx_[T].noalias() += Vxx_[T] * fs_[T];
  stop_ = 0;
}

bool SolverFDDP::backwardPass() {
  backwardTerminal();
  for (int t = problem_->T() - 1; t >= 0; --t) {
    // The previous node's derivatives were written long ago by calcDiff and are out of cache by
    // now; fetch them into L2 while this node's products run (~100 KB-200 KB at TALOS sizes).
    if (t > 0) prefetchDerivatives(problem_->runningData(t - 1));
    if (!backwardStep(t)) return false;
  }
  return true;
}

bool SolverFDDP::diffAndBackward(double& t_steps) {
  const int T = problem_->T();
  const int round = ++round_;
  // Item i is node T - i: the pool hands out the nodes in the order the backward pass needs them.
  auto node = [&](int i) {
    problem_->evaluateNode(T - i, xs_, us_, EvalMode::DiffOnly);
    ready_[T - i].store(round, std::memory_order_release);
  };
  auto ready = [&](int t) { return ready_[t].load(std::memory_order_acquire) == round; };
  pool_.start(T + 1, node);
  t_steps = 0;
  bool ok = true;
  for (int t = T; t >= 0 && ok; --t) {
    pool_.helpUntil([&] { return ready(t); });
    const auto t0 = Clock::now();
    if (t == T)
      backwardTerminal();
    else
      ok = backwardStep(t);
    t_steps += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  pool_.finish();  // a failed step leaves nodes to evaluate: the retries need them
  return ok;
}

bool SolverFDDP::backwardStep(int t) {
  const ActionData& d = problem_->runningData(t);
  const int nu = problem_->nu(t);
  const int nz = ndx_ + nu;
  const MatrixXd& Vxx_p = Vxx_[t + 1];
  const VectorXd& Vx_p = Vx_[t + 1];
  VectorXd& Vx = Vx_[t];
  MatrixXd& Vxx = Vxx_[t];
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
    // Vx = Qx + K^T Qu + Qxu k + K^T Quu k, where Newton gains cancel the last two terms;
    // Vxx = Qxx + Qxu K (upper, then mirrored): see GainResult.
    Vx.noalias() += K.transpose() * Qu;
    if (g == GainResult::FreeSubspace) {
      Vx.noalias() += Qxu * k;
      Vx.noalias() += K.transpose() * Quuk;
    }
    Vxx.triangularView<Eigen::Upper>() += Qxu * K;
    mirrorUpper(Vxx);
  } else {
    mirrorUpper(Vxx);
  }
  Vxx.diagonal().array() += reg_;
  if (!is_feasible_) Vx.noalias() += Vxx * fs_[t];
  if (!Vx.allFinite() || !std::isfinite(Vxx(0, 0))) return false;
  return true;
}

}  // namespace runtime
