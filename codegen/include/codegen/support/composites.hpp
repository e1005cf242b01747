// Kernels composed from straight-line leaves and dense algebra, written once for both the
// generated library (NV, NC fixed: buffers on the stack, no heap) and the reference
// (Eigen::Dynamic). `Leaves` provides the straight-line kernels under generic names.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "codegen/support/sensitivities.hpp"

namespace codegen::support {

template <int R, int C>
using Buffer = Eigen::Matrix<double, R, C>;

// a = FD(q, v, tau) and its derivatives: da/dx = -M^{-1} dRNEA/dx at (q, v, a), da/dtau = M^{-1}.
template <int NV, class Leaves>
void forward_dynamics_derivatives(const Leaves& k, int nv, const double* q, const double* v, const double* tau,
                                  double* a, double* da_dq, double* da_dv, double* da_dtau) {
  Buffer<NV, NV> M(nv, nv);
  k.forward_dynamics(q, v, tau, a);
  k.crba(q, M.data());
  k.rnea_derivatives(q, v, a, da_dq, da_dv);
  const Eigen::LLT<Buffer<NV, NV>> llt(M);
  Eigen::Map<Buffer<NV, NV>> dq(da_dq, nv, nv), dv(da_dv, nv, nv), dtau(da_dtau, nv, nv);
  llt.solveInPlace(dq);
  llt.solveInPlace(dv);
  dq = -dq;
  dv = -dv;
  dtau.setIdentity();
  llt.solveInPlace(dtau);
}

// Contact dynamics and its derivatives from the KKT residuals
// r1 = RNEA(q, v, a) - J^T lambda - tau and r2 = stabilised constraint acceleration.
template <int NV, int NC, class Leaves>
void contact_dynamics_derivatives(const Leaves& k, int nv, int nc, const double* q, const double* v,
                                  const double* tau, const double* gains, const double* ref, double* a, double* lambda,
                                  double* da_dq, double* da_dv, double* da_dtau, double* dl_dq, double* dl_dv,
                                  double* dl_dtau) {
  Buffer<NV, NV> M(nv, nv), r1q(nv, nv), r1v(nv, nv), force(nv, nv);
  Buffer<NC, NV> J(nc, nv), r2q(nc, nv), r2v(nc, nv);
  k.contact_dynamics(q, v, tau, gains, ref, a, lambda);
  k.crba(q, M.data());
  k.contact_jacobian(q, J.data());
  k.rnea_derivatives(q, v, a, r1q.data(), r1v.data());
  k.contact_force_derivatives(q, lambda, force.data());
  r1q -= force;
  k.contact_acceleration_derivatives(q, v, a, gains, ref, r2q.data(), r2v.data());
  const KktSensitivities<NV, NC> kkt(nv, nc, M.data(), J.data());
  kkt.apply(r1q.data(), r2q.data(), da_dq, dl_dq);
  kkt.apply(r1v.data(), r2v.data(), da_dv, dl_dv);
  kkt.apply_tau(da_dtau, dl_dtau);
}

// Impulse dynamics and its derivatives from r1 = M(q)(v+ - v) - J^T impulse and
// r2 = J(q)(v+ + e v); M(q) dv comes from RNEA at zero velocity minus gravity.
template <int NV, int NC, class Leaves>
void impulse_dynamics_derivatives(const Leaves& k, int nv, int nc, const double* q, const double* v,
                                  const double* restitution, double* v_plus, double* impulse, double* dvp_dq,
                                  double* dvp_dv, double* di_dq, double* di_dv) {
  Buffer<NV, NV> M(nv, nv), r1q(nv, nv), scratch(nv, nv), unused(nv, nv);
  Buffer<NC, NV> J(nc, nv), r2q(nc, nv);
  Buffer<NV, 1> dv(nv), zero = Buffer<NV, 1>::Zero(nv), w(nv);
  k.impulse_dynamics(q, v, restitution, v_plus, impulse);
  k.crba(q, M.data());
  k.contact_jacobian(q, J.data());
  const Eigen::Map<const Buffer<NV, 1>> vm(v, nv), vp(v_plus, nv);
  dv = vp - vm;
  w = vp + restitution[0] * vm;
  k.rnea_derivatives(q, zero.data(), dv.data(), r1q.data(), unused.data());
  k.rnea_derivatives(q, zero.data(), zero.data(), scratch.data(), unused.data());  // gravity's part
  r1q -= scratch;
  k.contact_force_derivatives(q, impulse, scratch.data());
  r1q -= scratch;
  k.contact_velocity_derivatives(q, w.data(), r2q.data());
  const KktSensitivities<NV, NC> kkt(nv, nc, M.data(), J.data());
  kkt.apply(r1q.data(), r2q.data(), dvp_dq, di_dq);
  kkt.apply_impulse_velocity(J.data(), restitution[0], dvp_dv, di_dv);
}

}  // namespace codegen::support
