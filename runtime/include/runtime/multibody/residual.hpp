#pragma once
// A cost residual r(x, u) (nr) with analytic Jacobians Rx = dr/dx (nr x ndx, tangent
// coordinates: columns [dq (nv), dv (nv)]) and Ru = dr/du (nr x nu).
// Residuals are immutable during a solve (their references are changed between solves by the
// task builder, through the setters of the concrete types), const, allocation-free, and read
// kinematics/dynamics only from the MultibodyData the action model filled.
// calcDiff writes every entry of Rx and Ru (zeros included).
#include <string>

#include "runtime/multibody/multibody_data.hpp"
#include "runtime/types.hpp"

namespace runtime {

class Residual {
 public:
  Residual(std::string type, int nr) : type_(std::move(type)), nr_(nr) {}
  virtual ~Residual() = default;

  const std::string& type() const { return type_; }
  int nr() const { return nr_; }
  /// Kinematic / dynamic quantities the model must provide.
  virtual Needs needs() const { return {}; }
  /// Which columns of [Rx Ru] (z = (dq, dv, du)) may be non-zero; the cost stack forms its
  /// Gauss-Newton products on those only. StateDifference: Rx = blockdiag(B, I) with B the
  /// free-flyer's nb x nb block (nr = ndx), Ru = 0. Selection: [Rx Ru] = [0, I, 0].
  enum class Depends { Q, V, X, U, XU, StateDifference, Selection };
  virtual Depends depends() const { return needs().forces ? Depends::XU : Depends::X; }

  /// x (nx), u (nu; empty on impulse and terminal nodes), r (nr).
  virtual void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const = 0;
  /// Rx (nr x ndx), Ru (nr x nu).  Called after the model's calcDiff filled d's derivatives.
  virtual void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const = 0;

 private:
  std::string type_;
  int nr_;
};

/// A residual of Depends::StateDifference (Rx = blockdiag(B, I), Ru = 0): the cost stack reads its
/// Jacobian through baseJacobian alone, since writing the whole nr x (ndx + nu) one into the
/// node's cold scratch cost more than the rest of the term (TALOS: 66 KB per node).
class StateDifferenceResidual : public Residual {
 public:
  using Residual::Residual;
  Depends depends() const final { return Depends::StateDifference; }
  /// B (nb x nb, the free-flyer block) at x.
  virtual void baseJacobian(const MultibodyData& d, ConstVecRef x, MatRef B) const = 0;
};

/// A residual of Depends::Selection: [Rx Ru] = [0, I, 0], the identity block at columns
/// firstColumn(ndx) .. firstColumn(ndx) + nr - 1 of z = (dq, dv, du) (control and joint
/// regularisation, limits); the cost stack adds its Gauss-Newton terms to the diagonal without
/// writing or reading a Jacobian.
class SelectionResidual : public Residual {
 public:
  using Residual::Residual;
  Depends depends() const final { return Depends::Selection; }
  virtual int firstColumn(int ndx) const = 0;
};

}  // namespace runtime
