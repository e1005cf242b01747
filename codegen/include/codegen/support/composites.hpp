// Kernels composed from straight-line leaves and dense algebra, written once for both the
// generated library (NV, NC fixed: buffers on the stack, no heap) and the reference
// (Eigen::Dynamic). `Leaves` provides the straight-line kernels under generic names and row
// operations on row-major X (nv x cols) with the tree-sparse factors H of M = L^T D L:
// mass_solve_transposed (X <- L^{-T} X) and mass_solve_lower (X <- L^{-1} D^{-1} X); and, per
// contact set, with Z = L^{-T} J^T stored in columns zoff.. of X: project (T = Z^T D^{-1} X) and
// expand (X -= Z DL), which only touch each contact's path in the tree.
//
// Sensitivities of a KKT system [M -J^T; J 0] [dx; dl] = -[R1; R2] (one column per parameter):
// with W = L^{-T} R1 and L = (J M^{-1} J^T)^{-1} = (Z^T D^{-1} Z)^{-1},
//   dl = L (Z^T D^{-1} W - R2),   dx = -L^{-1} D^{-1} (W - Z dl).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#if defined(__AVX__)
#include <immintrin.h>
#endif

#include "codegen/support/fd_rhs_layout.hpp"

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

// out(r, c) = sign * X(r, c) for r < rows, c < cols, with X row-major (row length ld) and out
// column-major (column length rows): the transposition from the solves' row layout to the
// outputs', in 4 x 4 register tiles where AVX is available. sign is +-1, so the copy is exact.
inline void copy_transposed(const double* X, int ld, int rows, int cols, double sign, double* out) {
  int r = 0;
#if defined(__AVX__)
  const __m256d s = _mm256_set1_pd(sign);
  for (; r + 4 <= rows; r += 4) {
    const double* x = X + r * ld;
    int c = 0;
    for (; c + 4 <= cols; c += 4) {
      const __m256d a = _mm256_loadu_pd(x + c), b = _mm256_loadu_pd(x + ld + c);
      const __m256d e = _mm256_loadu_pd(x + 2 * ld + c), f = _mm256_loadu_pd(x + 3 * ld + c);
      const __m256d ab0 = _mm256_unpacklo_pd(a, b), ab1 = _mm256_unpackhi_pd(a, b);  // a0 b0 a2 b2, a1 b1 a3 b3
      const __m256d ef0 = _mm256_unpacklo_pd(e, f), ef1 = _mm256_unpackhi_pd(e, f);
      double* o = out + r + rows * c;
      _mm256_storeu_pd(o, _mm256_mul_pd(s, _mm256_permute2f128_pd(ab0, ef0, 0x20)));
      _mm256_storeu_pd(o + rows, _mm256_mul_pd(s, _mm256_permute2f128_pd(ab1, ef1, 0x20)));
      _mm256_storeu_pd(o + 2 * rows, _mm256_mul_pd(s, _mm256_permute2f128_pd(ab0, ef0, 0x31)));
      _mm256_storeu_pd(o + 3 * rows, _mm256_mul_pd(s, _mm256_permute2f128_pd(ab1, ef1, 0x31)));
    }
    for (; c < cols; ++c)
      for (int i = 0; i < 4; ++i) out[r + i + rows * c] = sign * x[i * ld + c];
  }
#endif
  // Offsets in ptrdiff_t: with int, GCC's loop analysis warns that an int offset would overflow
  // after 2^25 iterations (it cannot bound cols here).
  for (; r < rows; ++r)
    for (std::ptrdiff_t c = 0; c < cols; ++c) out[r + rows * c] = sign * X[std::ptrdiff_t(r) * ld + c];
}

// a = FD(q, v, tau) and its derivatives: da/dx = -M^{-1} dRNEA/dx at (q, v, a), da/dtau = M^{-1}.
// One straight-line kernel gives a, the factors of M and the right-hand sides in the solves'
// layout (fd_rhs_layout.hpp); FF: free-flyer base.
template <int NV, bool FF, class Leaves>
void forward_dynamics_derivatives(const Leaves& k, int nv, const double* q, const double* v, const double* tau,
                                  double* a, double* da_dq, double* da_dv, double* da_dtau) {
  constexpr int C = NV == kDyn ? kDyn : fd_rhs_layout(NV, FF).stride;
  const FdRhsLayout l = fd_rhs_layout(nv, FF);
  Buffer<NV, NV> H(nv, nv);
  RowBuffer<NV, C> X(nv, l.stride);
  k.forward_dynamics_derivatives_rhs(q, v, tau, a, H.data(), X.data());
  k.template mass_solve_transposed<C>(H.data(), X.data(), l.stride);
  k.template mass_solve_lower<C>(H.data(), X.data(), l.stride);
  for (int e = 0; e < nv * l.skip; ++e) da_dq[e] = 0.0;
  copy_transposed(X.data() + l.dq, l.stride, nv, nv - l.skip, -1.0, da_dq + nv * l.skip);
  copy_transposed(X.data() + l.dv, l.stride, nv, nv, -1.0, da_dv);
  copy_transposed(X.data() + l.tau, l.stride, nv, nv, 1.0, da_dtau);
}

// Solves the KKT columns in place. On entry X = [R1 columns | J^T at zoff | padding] and R2 holds
// the constraint residual partials for the first R2.cols() columns (the rest have R2 = 0); on
// exit X's first zoff columns are dx (with the sign of M^{-1}(R1 - J^T dl), so dx = -X), its
// J^T columns are Y = M^{-1} J^T, and dl holds the multiplier sensitivities. L = (J M^-1 J^T)^-1.
template <int NV, int NC, int C, int ZOFF, class Leaves, class R2Block>
void solve_kkt_columns(const Leaves& k, const double* H, int nc, int cols, int zoff, RowBuffer<NV, C>& X,
                       const R2Block& R2, RowBuffer<NC, C>& dl, Buffer<NC, NC>& L) {
  RowBuffer<NC, C> T(nc, cols);
  k.template mass_solve_transposed<C>(H, X.data(), cols);
  k.template project<C, ZOFF>(H, X.data(), T.data(), cols, zoff);
  L.setIdentity(nc, nc);
  Eigen::LLT<Buffer<NC, NC>>(T.middleCols(zoff, nc)).solveInPlace(L);
  T.leftCols(R2.cols()) -= R2;
  dl.setZero(nc, cols);
  dl.leftCols(zoff).noalias() = L * T.leftCols(zoff);
  k.template expand<C, ZOFF>(X.data(), dl.data(), cols, zoff);
  k.template mass_solve_lower<C>(H, X.data(), cols);
}

// Contact dynamics and its derivatives from the KKT residuals
// r1 = RNEA(q, v, a) - J^T lambda - tau and r2 = stabilised constraint acceleration.
template <int NV, int NC, class Leaves>
void contact_dynamics_derivatives(const Leaves& k, int nv, int nc, const double* q, const double* v,
                                  const double* tau, const double* gains, const double* ref, double* a, double* lambda,
                                  double* da_dq, double* da_dv, double* da_dtau, double* dl_dq, double* dl_dv,
                                  double* dl_dtau) {
  constexpr int C = padded(plus(times(3, NV), NC));  // columns: R1q | R1v | R1tau = -I | J^T | padding
  constexpr int ZOFF = times(3, NV);
  const int cols = padded_runtime(3 * nv + nc), zoff = 3 * nv;
  Buffer<NV, NV> H(nv, nv), r1q(nv, nv), r1v(nv, nv), force(nv, nv);
  Buffer<NC, NV> J(nc, nv);
  Buffer<NC, times(2, NV)> R2(nc, 2 * nv);
  RowBuffer<NV, C> X(nv, cols);
  RowBuffer<NC, C> dl(nc, cols);
  Buffer<NC, NC> L(nc, nc);
  k.contact_dynamics_factor(q, v, tau, gains, ref, a, lambda, H.data());
  k.contact_jacobian(q, J.data());
  k.rnea_derivatives(q, v, a, r1q.data(), r1v.data());
  k.contact_force_derivatives(q, lambda, force.data());
  k.contact_acceleration_derivatives(q, v, a, gains, ref, R2.data(), R2.data() + nc * nv);
  X.leftCols(nv) = r1q - force;
  X.middleCols(nv, nv) = r1v;
  X.middleCols(2 * nv, nv) = -Buffer<NV, NV>::Identity(nv, nv);
  X.middleCols(zoff, nc) = J.transpose();
  X.rightCols(cols - zoff - nc).setZero();
  solve_kkt_columns<NV, NC, C, ZOFF>(k, H.data(), nc, cols, zoff, X, R2, dl, L);
  copy_transposed(X.data(), cols, nv, nv, -1.0, da_dq);
  copy_transposed(X.data() + nv, cols, nv, nv, -1.0, da_dv);
  copy_transposed(X.data() + 2 * nv, cols, nv, nv, -1.0, da_dtau);
  copy_transposed(dl.data(), cols, nc, nv, 1.0, dl_dq);
  copy_transposed(dl.data() + nv, cols, nc, nv, 1.0, dl_dv);
  copy_transposed(dl.data() + 2 * nv, cols, nc, nv, 1.0, dl_dtau);
}

// Impulse dynamics and its derivatives from r1 = M(q)(v+ - v) - J^T impulse and
// r2 = J(q)(v+ + e v); M(q) dv comes from RNEA at zero velocity minus gravity. With respect to
// v (R1 = -M, R2 = e J) in closed form: dv+/dv = I - (1 + e) Y L J, dimpulse/dv = -(1 + e) L J,
// with Y = M^{-1} J^T, which the Z columns of X hold after the solve.
template <int NV, int NC, class Leaves>
void impulse_dynamics_derivatives(const Leaves& k, int nv, int nc, const double* q, const double* v,
                                  const double* restitution, double* v_plus, double* impulse, double* dvp_dq,
                                  double* dvp_dv, double* di_dq, double* di_dv) {
  constexpr int C = padded(plus(NV, NC));  // columns: R1q | J^T | padding
  constexpr int ZOFF = NV;
  const int cols = padded_runtime(nv + nc), zoff = nv;
  Buffer<NV, NV> H(nv, nv), r1q(nv, nv), scratch(nv, nv), unused(nv, nv);
  Buffer<NC, NV> J(nc, nv), r2q(nc, nv);
  Buffer<NV, 1> dv(nv), zero = Buffer<NV, 1>::Zero(nv), w(nv);
  RowBuffer<NV, C> X(nv, cols);
  RowBuffer<NC, C> di(nc, cols);
  Buffer<NC, NC> L(nc, nc);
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
  X.middleCols(zoff, nc) = J.transpose();
  X.rightCols(cols - zoff - nc).setZero();
  solve_kkt_columns<NV, NC, C, ZOFF>(k, H.data(), nc, cols, zoff, X, r2q, di, L);
  copy_transposed(X.data(), cols, nv, nv, -1.0, dvp_dq);
  copy_transposed(di.data(), cols, nc, nv, 1.0, di_dq);
  const Buffer<NV, NC> Y = X.middleCols(zoff, nc);
  const Buffer<NC, NV> LJ = L * J;
  Out<NC, NV>(di_dv, nc, nv) = -(1 + e) * LJ;
  Out<NV, NV> dvv(dvp_dv, nv, nv);
  dvv.setIdentity();
  dvv.noalias() -= (1 + e) * Y * LJ;
}

}  // namespace codegen::support
