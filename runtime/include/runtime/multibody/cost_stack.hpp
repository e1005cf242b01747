#pragma once
// A sum of named cost terms: cost = sum_k weight_k * a_k(r_k(x, u)).
// Terms can be re-weighted or switched off between solves (setWeight, setActive): together with
// a WeightSchedule over time this is the per-node weight schedule of the task builder.
// The scratch (residuals, Jacobians, activation derivatives) lives in CostScratch, part of the
// node's data, sized with fixed capacities so any stack of one robot fits any node's data.
#include <memory>
#include <string>
#include <vector>

#include "runtime/multibody/activation.hpp"
#include "runtime/multibody/residual.hpp"

namespace runtime {

struct Cost {
  std::string name;
  std::shared_ptr<Residual> residual;
  Activation activation;
  double weight = 1.0;
  bool active = true;
};

/// Per-node scratch of a CostStack. Capacities: the stack's total rows and its largest residual.
struct CostScratch {
  static constexpr int kMaxTotalRows = 1024;
  static constexpr int kMaxResidualRows = 160;
  CostScratch(int ndx, int nu_max);
  VectorXd r;           // (kMaxTotalRows) residuals of all terms, back to back
  VectorXd Rx, Ru;      // (kMaxResidualRows x ndx), (kMaxResidualRows x nu_max): one term at a time
  VectorXd Ar, Arr;     // (kMaxResidualRows)
  MatrixXd WR;          // (kMaxResidualRows x (ndx + nu_max)) diag(a'') [Rx Ru]
};

class CostStack {
 public:
  CostStack(int ndx, int nu) : ndx_(ndx), nu_(nu) {}

  /// Adds a term; throws std::invalid_argument on a duplicate name, an activation of another
  /// size than the residual, or a residual above CostScratch's capacities.
  Cost& add(const std::string& name, std::shared_ptr<Residual> residual, double weight,
            Activation activation);
  Cost& add(const std::string& name, std::shared_ptr<Residual> residual, double weight = 1.0);
  /// nullptr if absent
  Cost* find(const std::string& name);
  const Cost* find(const std::string& name) const;
  /// Throw std::out_of_range naming the term if absent.
  void setWeight(const std::string& name, double weight);
  void setActive(const std::string& name, bool active);
  template <class R>
  R& residual(const std::string& name) { return dynamic_cast<R&>(*get(name).residual); }

  const std::vector<Cost>& terms() const { return terms_; }
  int ndx() const { return ndx_; }
  int nu() const { return nu_; }
  int totalRows() const;
  Needs needs() const;  // union over the active and inactive terms (switching must not resize)

  /// Total cost; stores every term's residual in s.r.
  double calc(CostScratch& s, const MultibodyData& d, ConstVecRef x, ConstVecRef u) const;
  /// Adds the gradient and Gauss-Newton Hessian of the total cost (after calc at the same point):
  /// Lx (ndx), Lu (nu), Lxx (ndx x ndx, full symmetric), Lxu (ndx x nu), Luu (nu x nu, full).
  /// The caller zeroes them first.
  void calcDiff(CostScratch& s, const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef Lx, VecRef Lu,
                StridedMatMap Lxx, StridedMatMap Lxu, StridedMatMap Luu) const;

 private:
  Cost& get(const std::string& name);
  int ndx_, nu_;
  std::vector<Cost> terms_;
};

}  // namespace runtime
