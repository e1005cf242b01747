#pragma once
// x = (q, v) over a configuration manifold given by generated kernels (raw double arrays,
// column-major, the signatures of build/models/<robot>/include/robots/<robot>/kernels.hpp):
//   integrate(q, v, q_out)                      q_out = q (+) v
//   difference(q0, q1, v)                       v = q1 (-) q0
//   integrate_jacobians(q, v, d_q, d_v)         (nv x nv) each
//   difference_jacobians(q0, q1, d_q0, d_q1)    (nv x nv) each
// nx = nq + nv, ndx = 2 nv; velocities are Euclidean. Robot-independent: bind e.g.
//   StateMultibody(talos::nq, talos::nv, {&talos::integrate, &talos::difference,
//                  &talos::integrate_jacobians, &talos::difference_jacobians})
// Allocation-free and thread-safe: the kernels' nv x nv Jacobian outputs are written into the
// caller's (contiguous) ndx x ndx matrices and moved to their place in place; a strided J goes
// through a stack buffer (nv <= 64).
#include "runtime/state.hpp"

namespace runtime {

struct ConfigurationKernels {
  void (*integrate)(const double* q, const double* v, double* q_out) = nullptr;
  void (*difference)(const double* q0, const double* q1, double* v) = nullptr;
  void (*integrate_jacobians)(const double* q, const double* v, double* d_q, double* d_v) = nullptr;
  void (*difference_jacobians)(const double* q0, const double* q1, double* d_q0, double* d_q1) = nullptr;
};

class StateMultibody final : public StateSpace {
 public:
  StateMultibody(int nq, int nv, const ConfigurationKernels& k);
  int nq() const { return nq_; }
  int nv() const { return nv_; }
  const ConfigurationKernels& kernels() const { return k_; }
  void integrate(ConstVecRef x, ConstVecRef dx, VecRef out) const override;
  void difference(ConstVecRef x0, ConstVecRef x1, VecRef out) const override;
  void integrateJacobians(ConstVecRef x, ConstVecRef dx, MatRef J_x, MatRef J_dx) const override;
  void differenceJacobians(ConstVecRef x0, ConstVecRef x1, MatRef J_x0, MatRef J_x1) const override;

 private:
  int nq_, nv_;
  ConfigurationKernels k_;
};

}  // namespace runtime
