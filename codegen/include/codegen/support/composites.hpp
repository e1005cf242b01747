// Kernels composed from straight-line leaves and dense algebra, written once for both the
// generated library (NV, NC fixed: buffers on the stack, no heap) and the reference
// (Eigen::Dynamic). `Leaves` provides the straight-line kernels under generic names, and
// mass_solve_rows<COLS>(H, X, cols): X <- M^{-1} X for a row-major X, by the tree-sparse factors.
//
// Sensitivities of a KKT system [M -J^T; J 0] [dx; dl] = -[R1; R2] (one column per parameter):
// with P = M^{-1} R1, Y = M^{-1} J^T and L = (J Y)^{-1},  dl = L (J P - R2),  dx = -P + Y dl.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace codegen::support {

constexpr int kDyn = Eigen::Dynamic;
constexpr int times(int k, int n) { return n == kDyn ? kDyn : k * n; }
constexpr int plus(int a, int b) { return a == kDyn || b == kDyn ? kDyn : a + b; }
// Row length of the solve buffers: a multiple of sixteen (the generated solve's column block).
constexpr int padded(int n) { return n == kDyn ? kDyn : (n + 15) / 16 * 16; }
inline int padded_runtime(int n) { return (n + 15) / 16 * 16; }

template <int R, int C>
using Buffer = Eigen::Matrix<double, R, C>;
template <int R, int C>
using RowBuffer = Eigen::Matrix<double, R, C, C == 1 ? Eigen::ColMajor : Eigen::RowMajor>;
template <int R, int C>
using Out = Eigen::Map<Eigen::Matrix<double, R, C>>;

// a = FD(q, v, tau) and its derivatives: da/dx = -M^{-1} dRNEA/dx at (q, v, a), da/dtau = M^{-1}.
template <int NV, class Leaves>
void forward_dynamics_derivatives(const Leaves& k, int nv, const double* q, const double* v, const double* tau,
                                  double* a, double* da_dq, double* da_dv, double* da_dtau) {
  constexpr int C = padded(times(3, NV));
  const int cols = padded_runtime(3 * nv);
  Buffer<NV, NV> H(nv, nv), dq(nv, nv), dv(nv, nv);
  RowBuffer<NV, C> X(nv, cols);
  k.forward_dynamics_factor(q, v, tau, a, H.data());
  k.rnea_derivatives(q, v, a, dq.data(), dv.data());
  X.leftCols(nv) = dq;
  X.middleCols(nv, nv) = dv;
  X.middleCols(2 * nv, nv).setIdentity();
  X.rightCols(cols - 3 * nv).setZero();
  k.template mass_solve_rows<C>(H.data(), X.data(), cols);
  Out<NV, NV>(da_dq, nv, nv) = -X.leftCols(nv);
  Out<NV, NV>(da_dv, nv, nv) = -X.middleCols(nv, nv);
  Out<NV, NV>(da_dtau, nv, nv) = X.middleCols(2 * nv, nv);
}

// Contact dynamics and its derivatives from the KKT residuals
// r1 = RNEA(q, v, a) - J^T lambda - tau and r2 = stabilised constraint acceleration.
template <int NV, int NC, class Leaves>
void contact_dynamics_derivatives(const Leaves& k, int nv, int nc, const double* q, const double* v,
                                  const double* tau, const double* gains, const double* ref, double* a, double* lambda,
                                  double* da_dq, double* da_dv, double* da_dtau, double* dl_dq, double* dl_dv,
                                  double* dl_dtau) {
  constexpr int C = padded(plus(times(3, NV), NC));  // columns: R1q | R1v | identity | J^T | padding
  const int cols = padded_runtime(3 * nv + nc);
  Buffer<NV, NV> H(nv, nv), r1q(nv, nv), r1v(nv, nv), force(nv, nv);
  Buffer<NC, NV> J(nc, nv);
  Buffer<NC, times(2, NV)> R2(nc, 2 * nv);
  RowBuffer<NV, C> X(nv, cols);
  k.contact_dynamics(q, v, tau, gains, ref, a, lambda);
  k.mass_factor(q, H.data());
  k.contact_jacobian(q, J.data());
  k.rnea_derivatives(q, v, a, r1q.data(), r1v.data());
  k.contact_force_derivatives(q, lambda, force.data());
  k.contact_acceleration_derivatives(q, v, a, gains, ref, R2.data(), R2.data() + nc * nv);
  X.leftCols(nv) = r1q - force;
  X.middleCols(nv, nv) = r1v;
  X.middleCols(2 * nv, nv).setIdentity();
  X.middleCols(3 * nv, nc) = J.transpose();
  X.rightCols(cols - 3 * nv - nc).setZero();
  k.template mass_solve_rows<C>(H.data(), X.data(), cols);
  const auto P = X.leftCols(2 * nv);
  const auto Minv = X.middleCols(2 * nv, nv);
  const Buffer<NV, NC> Y = X.middleCols(3 * nv, nc);
  Buffer<NC, NC> L = Buffer<NC, NC>::Identity(nc, nc);
  Eigen::LLT<Buffer<NC, NC>>(J * Y).solveInPlace(L);
  Buffer<NC, times(2, NV)> dl(nc, 2 * nv);
  dl.noalias() = J * P;
  dl -= R2;
  dl = L * dl;
  Out<NC, NV>(dl_dq, nc, nv) = dl.leftCols(nv);
  Out<NC, NV>(dl_dv, nc, nv) = dl.rightCols(nv);
  Out<NV, NV> daq(da_dq, nv, nv), dav(da_dv, nv, nv);
  daq = -P.leftCols(nv);
  daq.noalias() += Y * dl.leftCols(nv);
  dav = -P.rightCols(nv);
  dav.noalias() += Y * dl.rightCols(nv);
  const Buffer<NC, NV> LYt = L * Y.transpose();
  Out<NC, NV>(dl_dtau, nc, nv) = -LYt;
  Out<NV, NV> dat(da_dtau, nv, nv);
  dat = Minv;
  dat.noalias() -= Y * LYt;
}

// Impulse dynamics and its derivatives from r1 = M(q)(v+ - v) - J^T impulse and
// r2 = J(q)(v+ + e v); M(q) dv comes from RNEA at zero velocity minus gravity. With respect to
// v (R1 = -M, R2 = e J) in closed form: dv+/dv = I - (1 + e) Y L J, dimpulse/dv = -(1 + e) L J.
template <int NV, int NC, class Leaves>
void impulse_dynamics_derivatives(const Leaves& k, int nv, int nc, const double* q, const double* v,
                                  const double* restitution, double* v_plus, double* impulse, double* dvp_dq,
                                  double* dvp_dv, double* di_dq, double* di_dv) {
  constexpr int C = padded(plus(NV, NC));  // columns: R1q | J^T | padding
  const int cols = padded_runtime(nv + nc);
  Buffer<NV, NV> H(nv, nv), r1q(nv, nv), scratch(nv, nv), unused(nv, nv);
  Buffer<NC, NV> J(nc, nv), r2q(nc, nv);
  Buffer<NV, 1> dv(nv), zero = Buffer<NV, 1>::Zero(nv), w(nv);
  RowBuffer<NV, C> X(nv, cols);
  const double e = restitution[0];
  k.impulse_dynamics(q, v, restitution, v_plus, impulse);
  k.mass_factor(q, H.data());
  k.contact_jacobian(q, J.data());
  const Eigen::Map<const Buffer<NV, 1>> vm(v, nv), vp(v_plus, nv);
  dv = vp - vm;
  w = vp + e * vm;
  k.rnea_derivatives(q, zero.data(), dv.data(), r1q.data(), unused.data());
  k.rnea_derivatives(q, zero.data(), zero.data(), scratch.data(), unused.data());  // gravity's part
  r1q -= scratch;
  k.contact_force_derivatives(q, impulse, scratch.data());
  r1q -= scratch;
  k.contact_velocity_derivatives(q, w.data(), r2q.data());
  X.leftCols(nv) = r1q;
  X.middleCols(nv, nc) = J.transpose();
  X.rightCols(cols - nv - nc).setZero();
  k.template mass_solve_rows<C>(H.data(), X.data(), cols);
  const auto P = X.leftCols(nv);
  const Buffer<NV, NC> Y = X.middleCols(nv, nc);
  Buffer<NC, NC> L = Buffer<NC, NC>::Identity(nc, nc);
  Eigen::LLT<Buffer<NC, NC>>(J * Y).solveInPlace(L);
  Buffer<NC, NV> di(nc, nv);
  di.noalias() = J * P;
  di -= r2q;
  di = L * di;
  Out<NC, NV>(di_dq, nc, nv) = di;
  Out<NV, NV> dvq(dvp_dq, nv, nv), dvv(dvp_dv, nv, nv);
  dvq = -P;
  dvq.noalias() += Y * di;
  const Buffer<NC, NV> LJ = L * J;
  Out<NC, NV>(di_dv, nc, nv) = -(1 + e) * LJ;
  dvv.setIdentity();
  dvv.noalias() -= (1 + e) * Y * LJ;
}

}  // namespace codegen::support
