#pragma once
// Action models: one node of the shooting problem.
//
// Model / data split (as Pinocchio's Model/Data and Crocoddyl's ActionModel/ActionData):
//  - ActionModel is an immutable description (dimensions, weights, references, limits). calc()
//    and calcDiff() are const and write only into the ActionData passed in, so one model can be
//    shared by every node of a phase and evaluated for several nodes concurrently.
//  - ActionData holds every buffer one node writes. It is created once, by the model, for the
//    largest control dimension the node may ever take (nu_max), so re-binding a node to another
//    model with nu <= nu_max (an impact node has nu = 0) never resizes anything.
//
// Polymorphism: virtual calls, one per node and per pass (calc, calcDiff), never per scalar. A
// node's calcDiff on TALOS costs tens of microseconds; a virtual call costs nanoseconds. Virtual
// dispatch lets one timeline mix heterogeneous node types (contact phases, impact nodes, the
// terminal node) in one array without a type list or a std::variant spreading template
// instantiations through the solver; the solver core is compiled once, independently of the
// robot. All inner loops (Eigen products, generated kernels) are inside the virtual call.
//
// Contract the solver relies on:
//  - calc(d, x, u) writes d.xnext (nx) and d.cost (and model-private scratch); it must not write
//    the derivative fields below.
//  - calcDiff(d, x, u) is called right after calc(d, x, u) with the same x and u, and writes
//    Fx, Fu, Lx, Lu, Lxx, Luu, Lxu (it may reuse what calc left in the data). The derivative
//    buffers are not cleared between calls: write every entry (zeros included) each time.
//  - Derivatives are in tangent coordinates: Fx = d xnext / d x (ndx x ndx), Fu (ndx x nu).
//  - Matrices are column-major; Fx().data(), Fu().data() can be handed to generated kernels.
//  - No allocation, no exception, no locking inside calc/calcDiff.
//  - The terminal model has nu = 0; it is called with an empty u and only cost, Lx, Lxx matter.
#include <memory>

#include "runtime/state.hpp"
#include "runtime/types.hpp"

namespace runtime {

/// Blocks of the upper triangle of Lzz in z = (dq, dv, du) of a multibody state (nv = ndx / 2), as
/// bits (the transposed lower block is implied).
enum LzzBlock : unsigned { kQQ = 1, kQV = 2, kQU = 4, kVV = 8, kVU = 16, kUU = 32, kAllLzzBlocks = 63 };

class ActionData {
 public:
  ActionData(int nx, int ndx, int nu_max);
  virtual ~ActionData() = default;
  ActionData(const ActionData&) = delete;
  ActionData& operator=(const ActionData&) = delete;

  int nx() const { return nx_; }
  int ndx() const { return ndx_; }
  int nuMax() const { return nu_max_; }
  /// Control dimension of the model currently bound to this data (set by the problem).
  int nu() const { return nu_; }
  void setNu(int nu);  // precondition 0 <= nu <= nu_max; never allocates

  double cost = 0.0;
  VectorXd xnext;  // (nx)  f(x, u)

  // Derivatives, stacked in z = (dx, du) so that the backward pass forms the whole Q-function
  // Hessian with two products: Fxu = [Fx Fu] (ndx x (ndx+nu)), Lz = [Lx; Lu], Lzz = [[Lxx, Lxu],
  // [Lux, Luu]] ((ndx+nu) x (ndx+nu)). Storage is sized for nu_max and viewed at the current nu;
  // all views are column-major. Fx(), Fu(), Fxu(), Lx(), Lu(), Lz() are contiguous (hand
  // Fx().data() to a kernel writing an ndx x ndx column-major array); Lxx(), Lxu(), Luu() are
  // blocks of Lzz with leading dimension ndx+nu.
  // Models write Fx, Fu, Lx, Lu, Lxu and the full (symmetric) Lxx and Luu; the lower-left block
  // Lux of Lzz is never read.
  MatMap Fx() { return MatMap(fxu_.data(), ndx_, ndx_); }
  MatMap Fu() { return MatMap(fxu_.data() + ndx_ * ndx_, ndx_, nu_); }
  MatMap Fxu() { return MatMap(fxu_.data(), ndx_, ndx_ + nu_); }
  VecMap Lx() { return VecMap(lz_.data(), ndx_); }
  VecMap Lu() { return VecMap(lz_.data() + ndx_, nu_); }
  VecMap Lz() { return VecMap(lz_.data(), ndx_ + nu_); }
  StridedMatMap Lxx() { return strided(0, ndx_, ndx_); }
  StridedMatMap Lxu() { return strided(ndx_ * (ndx_ + nu_), ndx_, nu_); }
  StridedMatMap Luu() { return strided(ndx_ + ndx_ * (ndx_ + nu_), nu_, nu_); }
  MatMap Lzz() { return MatMap(lzz_.data(), ndx_ + nu_, ndx_ + nu_); }

  // Optional structure of [Fx Fu] for semi-implicit Euler on a multibody state x = (q, v),
  // ndx = 2 nv (q+ = q (+) dt v+, v+ = v + dt a):
  //   [Fx Fu] = [[Jq, 0, 0] + dt Jw D; D],   D = d v+ / d(dq, dv, du)  (nv x nz),
  //   Jq = blockdiag(Aq, I), Jw = blockdiag(Aw, I): the integrate Jacobians d(q (+) w)/dq and
  //   d(q (+) w)/dw at w = dt v+, identity but for the first nb coordinates (nb = 6 for a
  //   free-flyer, 0 for a fixed base).
  // A model that sets `structured` and fills D(), Aq(), Aw(), dt, nb (instead of Fxu) halves the
  // cost of the backward pass's Q = Lzz + F^T Vxx F. expandStructure() writes the dense Fxu from
  // them (for checks such as checkDerivatives).
  bool structured = false;
  double dt = 0.0;
  int nb = 0;
  // With structured: the blocks of Lzz (LzzBlock bits) that may hold non-zeros; the backward pass
  // reads only those (at TALOS sizes Lzz is 93 KB per node, cold by then).
  unsigned lzz_blocks = kAllLzzBlocks;
  MatMap D() { return MatMap(d_.data(), ndx_ / 2, ndx_ + nu_); }  // (nv x nz)
  MatMap Aq() { return MatMap(aq_.data(), nb, nb); }               // (nb x nb)
  MatMap Aw() { return MatMap(aw_.data(), nb, nb); }               // (nb x nb)
  ConstMatMap D() const { return ConstMatMap(d_.data(), ndx_ / 2, ndx_ + nu_); }
  ConstMatMap Aq() const { return ConstMatMap(aq_.data(), nb, nb); }
  ConstMatMap Aw() const { return ConstMatMap(aw_.data(), nb, nb); }
  void expandStructure();

  ConstMatMap Fx() const { return ConstMatMap(fxu_.data(), ndx_, ndx_); }
  ConstMatMap Fu() const { return ConstMatMap(fxu_.data() + ndx_ * ndx_, ndx_, nu_); }
  ConstMatMap Fxu() const { return ConstMatMap(fxu_.data(), ndx_, ndx_ + nu_); }
  ConstVecMap Lx() const { return ConstVecMap(lz_.data(), ndx_); }
  ConstVecMap Lu() const { return ConstVecMap(lz_.data() + ndx_, nu_); }
  ConstVecMap Lz() const { return ConstVecMap(lz_.data(), ndx_ + nu_); }
  ConstStridedMatMap Lxx() const { return cstrided(0, ndx_, ndx_); }
  ConstStridedMatMap Lxu() const { return cstrided(ndx_ * (ndx_ + nu_), ndx_, nu_); }
  ConstStridedMatMap Luu() const { return cstrided(ndx_ + ndx_ * (ndx_ + nu_), nu_, nu_); }
  ConstMatMap Lzz() const { return ConstMatMap(lzz_.data(), ndx_ + nu_, ndx_ + nu_); }

 private:
  StridedMatMap strided(int offset, int rows, int cols) {
    return StridedMatMap(lzz_.data() + offset, rows, cols, Eigen::OuterStride<>(ndx_ + nu_));
  }
  ConstStridedMatMap cstrided(int offset, int rows, int cols) const {
    return ConstStridedMatMap(lzz_.data() + offset, rows, cols, Eigen::OuterStride<>(ndx_ + nu_));
  }
  int nx_, ndx_, nu_max_, nu_;
  VectorXd fxu_;  // ndx * (ndx + nu_max)
  VectorXd lz_;   // ndx + nu_max
  VectorXd lzz_;  // (ndx + nu_max)^2
  VectorXd d_;    // (ndx / 2) * (ndx + nu_max)
  VectorXd aq_, aw_;  // (ndx / 2)^2 each
};

class ActionModel {
 public:
  ActionModel(std::shared_ptr<const StateSpace> state, int nu);
  virtual ~ActionModel() = default;

  const StateSpace& state() const { return *state_; }
  const std::shared_ptr<const StateSpace>& statePtr() const { return state_; }
  int nx() const { return state_->nx(); }
  int ndx() const { return state_->ndx(); }
  int nu() const { return nu_; }

  /// x (nx), u (nu). Writes d.xnext, d.cost.
  virtual void calc(ActionData& d, ConstVecRef x, ConstVecRef u) const = 0;
  /// x (nx), u (nu). Writes the derivatives; called right after calc(d, x, u).
  virtual void calcDiff(ActionData& d, ConstVecRef x, ConstVecRef u) const = 0;

  /// Creates a data for controls up to nu_max (>= nu()). Override to return a derived data
  /// holding model-private scratch (kernel outputs...). Called at set-up only.
  virtual std::unique_ptr<ActionData> createData(int nu_max) const;
  /// Whether d can serve this model (dimensions, and the derived type for overriding models).
  virtual bool checkData(const ActionData& d) const;

  /// Box limits on u used by SolverBoxFDDP (plain FDDP ignores them). Set at set-up.
  void setControlLimits(const VectorXd& lower, const VectorXd& upper);
  bool hasControlLimits() const { return has_limits_; }
  const VectorXd& controlLower() const { return u_lb_; }  // (nu)
  const VectorXd& controlUpper() const { return u_ub_; }  // (nu)

 private:
  std::shared_ptr<const StateSpace> state_;
  int nu_;
  bool has_limits_ = false;
  VectorXd u_lb_, u_ub_;
};

}  // namespace runtime
