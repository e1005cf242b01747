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
//    Fx, Fu, Lx, Lu, Lxx, Luu, Lxu (it may reuse what calc left in the data).
//  - Derivatives are in tangent coordinates: Fx = d xnext / d x (ndx x ndx), Fu (ndx x nu).
//  - Matrices are column-major; Fx.data(), Fu().data() etc. can be handed to generated kernels.
//  - No allocation, no exception, no locking inside calc/calcDiff.
//  - The terminal model has nu = 0; it is called with an empty u and only cost, Lx, Lxx matter.
#include <memory>

#include "runtime/state.hpp"
#include "runtime/types.hpp"

namespace runtime {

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
  VectorXd xnext;  // (nx)          f(x, u)
  MatrixXd Fx;     // (ndx x ndx)   d f / d x
  VectorXd Lx;     // (ndx)
  MatrixXd Lxx;    // (ndx x ndx)

  // Control-sized blocks live in storage sized for nu_max and are viewed at the current nu.
  MatMap Fu() { return MatMap(fu_.data(), ndx_, nu_); }     // (ndx x nu)
  VecMap Lu() { return VecMap(lu_.data(), nu_); }           // (nu)
  MatMap Luu() { return MatMap(luu_.data(), nu_, nu_); }    // (nu x nu)
  MatMap Lxu() { return MatMap(lxu_.data(), ndx_, nu_); }   // (ndx x nu)
  ConstMatMap Fu() const { return ConstMatMap(fu_.data(), ndx_, nu_); }
  ConstVecMap Lu() const { return ConstVecMap(lu_.data(), nu_); }
  ConstMatMap Luu() const { return ConstMatMap(luu_.data(), nu_, nu_); }
  ConstMatMap Lxu() const { return ConstMatMap(lxu_.data(), ndx_, nu_); }

 private:
  int nx_, ndx_, nu_max_, nu_;
  VectorXd fu_, lu_, luu_, lxu_;  // storage: ndx*nu_max, nu_max, nu_max^2, ndx*nu_max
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
