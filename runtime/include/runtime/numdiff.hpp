#pragma once
// Finite-difference check of an action model's first derivatives on the state manifold
// (perturbations through StateSpace::integrate, as Pinocchio's and Crocoddyl's numdiff do):
//   Fx e_i ~ [f(x (+) h e_i, u) (-) f0 - f(x (+) -h e_i, u) (-) f0] / 2h, with f0 = f(x, u), etc.
// Set-up / test tool: allocates, not for the hot path.
#include "runtime/action.hpp"

namespace runtime {

struct DerivativeErrors {
  // max |analytic - numerical| / max(1, max |numerical|), per block
  double Fx = 0, Fu = 0, Lx = 0, Lu = 0;
  double max() const;
};

/// h: step in tangent / control coordinates (central differences; error O(h^2)).
DerivativeErrors checkDerivatives(const ActionModel& model, ConstVecRef x, ConstVecRef u, double h = 1e-6);

}  // namespace runtime
