#pragma once
// State manifolds of the shooting problem.
//
// A state x lives in a manifold of representation size nx with tangent size ndx (TALOS:
// x = (q, v), nx = 39 + 38 = 77, ndx = 76). Every deviation the solver handles (gaps, feedback
// deviations, value-function gradients) is a tangent vector of size ndx.
//
// Conventions (the same as the generated kernels and as Crocoddyl):
//   integrate(x, dx, out):  out = x (+) dx
//   difference(x0, x1, out): out = x1 (-) x0, so that integrate(x0, out) == x1
// The output must not alias an input. Implementations must be thread-safe (const, no mutable
// state) and allocation-free: the solver calls them inside its hot loop.
#include "runtime/types.hpp"

namespace runtime {

class StateSpace {
 public:
  StateSpace(int nx, int ndx) : nx_(nx), ndx_(ndx) {}
  virtual ~StateSpace() = default;

  int nx() const { return nx_; }
  int ndx() const { return ndx_; }

  /// out = x (+) dx.  x (nx), dx (ndx), out (nx).
  virtual void integrate(ConstVecRef x, ConstVecRef dx, VecRef out) const = 0;
  /// out = x1 (-) x0.  x0, x1 (nx), out (ndx).
  virtual void difference(ConstVecRef x0, ConstVecRef x1, VecRef out) const = 0;
  /// J_x = d(x (+) dx)/dx, J_dx = d(x (+) dx)/d dx, both (ndx x ndx) in tangent coordinates.
  virtual void integrateJacobians(ConstVecRef x, ConstVecRef dx, MatRef J_x, MatRef J_dx) const = 0;
  /// J_x0 = d(x1 (-) x0)/dx0, J_x1 = d(x1 (-) x0)/dx1, both (ndx x ndx).
  virtual void differenceJacobians(ConstVecRef x0, ConstVecRef x1, MatRef J_x0, MatRef J_x1) const = 0;

 private:
  int nx_;
  int ndx_;
};

/// R^n: integrate is +, difference is -, Jacobians are +-identity.
class StateEuclidean final : public StateSpace {
 public:
  explicit StateEuclidean(int n) : StateSpace(n, n) {}
  void integrate(ConstVecRef x, ConstVecRef dx, VecRef out) const override;
  void difference(ConstVecRef x0, ConstVecRef x1, VecRef out) const override;
  void integrateJacobians(ConstVecRef x, ConstVecRef dx, MatRef J_x, MatRef J_dx) const override;
  void differenceJacobians(ConstVecRef x0, ConstVecRef x1, MatRef J_x0, MatRef J_x1) const override;
};

}  // namespace runtime
