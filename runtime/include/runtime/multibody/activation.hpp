#pragma once
// How a residual r (nr) becomes a cost a(r), with its gradient and (diagonal) Hessian in r:
//   Quadratic: a = 1/2 sum_i w_i r_i^2                                  (tracking, regularisation)
//   Barrier:   a = 1/2 sum_i w_i (max(r_i - ub_i, 0)^2 + max(lb_i - r_i, 0)^2)
//              zero inside [lb, ub]: joint / velocity limits, unilateral and friction-cone terms
//              (a penalty: the solver sees a quadratic wall, the bound is soft).
// The cost of a term is weight * a(r); the Hessian of the cost in (x, u) is Gauss-Newton,
// Rz^T diag(a'') Rz, as in Crocoddyl (the residuals' second derivatives are dropped).
#include <limits>

#include "runtime/types.hpp"

namespace runtime {

class Activation {
 public:
  enum class Kind { Quadratic, Barrier };

  /// 1/2 sum w_i r_i^2 with unit weights (nr rows).
  static Activation quadratic(int nr);
  /// 1/2 sum w_i r_i^2 (per-row weights, e.g. per-joint posture weights).
  static Activation weightedQuadratic(const VectorXd& w);
  /// Penalty outside [lower, upper] (use +-infinity for a one-sided bound), per-row weights w
  /// (empty: ones).
  static Activation barrier(const VectorXd& lower, const VectorXd& upper, const VectorXd& w = VectorXd());

  Kind kind() const { return kind_; }
  int nr() const { return static_cast<int>(w_.size()); }
  const VectorXd& weights() const { return w_; }
  const VectorXd& lower() const { return lb_; }  // (nr), Barrier only
  const VectorXd& upper() const { return ub_; }
  void setWeights(const VectorXd& w);  // same size
  void setBounds(const VectorXd& lower, const VectorXd& upper);  // Barrier only

  /// a(r)
  double value(ConstVecRef r) const;
  /// a(r), da/dr (nr), diagonal of d2a/dr2 (nr)
  double derivatives(ConstVecRef r, VecRef Ar, VecRef Arr) const;

 private:
  Kind kind_ = Kind::Quadratic;
  VectorXd w_, lb_, ub_;
};

}  // namespace runtime
