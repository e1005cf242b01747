// Kernels composed from straight-line leaves and dense algebra, written once for both the
// generated library (NV, NC fixed: buffers on the stack, no heap) and the reference
// (Eigen::Dynamic). Leaves are passed as callables with the generated kernels' signatures.
#pragma once

#include <Eigen/Core>

#include "codegen/support/sensitivities.hpp"

namespace codegen::support {

template <int R, int C>
using Buffer = Eigen::Matrix<double, R, C>;

constexpr int product(int a, int b) { return a == Eigen::Dynamic || b == Eigen::Dynamic ? Eigen::Dynamic : a * b; }

// fd_minv(q, v, tau, a, Minv), rnea_derivatives(q, v, a, dq, dv)
template <int NV, class FdMinv, class RneaDerivatives>
void forward_dynamics_derivatives(int nv, FdMinv&& fd_minv, RneaDerivatives&& rnea_derivatives, const double* q,
                                  const double* v, const double* tau, double* a, double* da_dq, double* da_dv,
                                  double* da_dtau) {
  Buffer<NV, NV> Minv(nv, nv), dq(nv, nv), dv(nv, nv);
  fd_minv(q, v, tau, a, Minv.data());
  rnea_derivatives(q, v, a, dq.data(), dv.data());
  forward_dynamics_sensitivities<NV>(nv, Minv.data(), dq.data(), dv.data(), da_dq, da_dv, da_dtau);
}

// operators(q, v, tau, gains, ref, a, lambda, Minv, J, Y, Lambda_inv),
// residual_derivatives(q, v, a, lambda, gains, ref, dr1_dq, dr1_dv, dr2_dq, dr2_dv)
template <int NV, int NC, class Operators, class ResidualDerivatives>
void contact_dynamics_derivatives(int nv, int nc, Operators&& operators, ResidualDerivatives&& residual_derivatives,
                                  const double* q, const double* v, const double* tau, const double* gains,
                                  const double* ref, double* a, double* lambda, double* da_dq, double* da_dv,
                                  double* da_dtau, double* dl_dq, double* dl_dv, double* dl_dtau) {
  Buffer<NV, NV> Minv(nv, nv), r1q(nv, nv), r1v(nv, nv);
  Buffer<NC, NV> J(nc, nv), r2q(nc, nv), r2v(nc, nv);
  Buffer<NV, NC> Y(nv, nc);
  Buffer<NC, NC> Li(nc, nc);
  operators(q, v, tau, gains, ref, a, lambda, Minv.data(), J.data(), Y.data(), Li.data());
  residual_derivatives(q, v, a, lambda, gains, ref, r1q.data(), r1v.data(), r2q.data(), r2v.data());
  const KktSensitivities<NV, NC> kkt(nv, nc, Minv.data(), Y.data(), Li.data());
  kkt.apply(r1q.data(), r2q.data(), da_dq, dl_dq);
  kkt.apply(r1v.data(), r2v.data(), da_dv, dl_dv);
  kkt.apply_tau(da_dtau, dl_dtau);
}

// operators(q, v, restitution, v_plus, impulse, Minv, J, Y, Lambda_inv),
// residual_derivatives(q, v, v_plus, impulse, restitution, dr1_dq, dr2_dq)
template <int NV, int NC, class Operators, class ResidualDerivatives>
void impulse_dynamics_derivatives(int nv, int nc, Operators&& operators, ResidualDerivatives&& residual_derivatives,
                                  const double* q, const double* v, const double* restitution, double* v_plus,
                                  double* impulse, double* dvp_dq, double* dvp_dv, double* di_dq, double* di_dv) {
  Buffer<NV, NV> Minv(nv, nv), r1q(nv, nv);
  Buffer<NC, NV> J(nc, nv), r2q(nc, nv);
  Buffer<NV, NC> Y(nv, nc);
  Buffer<NC, NC> Li(nc, nc);
  operators(q, v, restitution, v_plus, impulse, Minv.data(), J.data(), Y.data(), Li.data());
  residual_derivatives(q, v, v_plus, impulse, restitution, r1q.data(), r2q.data());
  const KktSensitivities<NV, NC> kkt(nv, nc, Minv.data(), Y.data(), Li.data());
  kkt.apply(r1q.data(), r2q.data(), dvp_dq, di_dq);
  kkt.apply_impulse_velocity(J.data(), restitution[0], dvp_dv, di_dv);
}

}  // namespace codegen::support
