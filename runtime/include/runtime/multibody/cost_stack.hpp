#pragma once
// A sum of named cost terms: cost = sum_k weight_k * a_k(r_k(x, u)).
// Terms can be re-weighted or switched off between solves (setWeight, setActive). Weights that
// vary over time are per node: the task builder (runtime/mpc) gives each node's stack the
// weights of its time (ramps, the reach's geometric growth, the hand's load ramp).
// The scratch (residuals, Jacobians, activation derivatives) lives in CostScratch, part of the
// node's data, sized with fixed capacities so any stack of one robot fits any node's data.
#include <memory>
#include <string>
#include <vector>

#include "runtime/action.hpp"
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
  VectorXd Rz;          // (kMaxResidualRows x (ndx + nu_max)) [Rx Ru] of one term
  VectorXd Ar, Arr;     // (kMaxResidualRows)
  VectorXd WR;          // (kMaxResidualRows x (ndx + nu_max)) sqrt(w a'') [Rx Ru] on the term's columns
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
  unsigned lzzBlocks() const { return lzz_blocks_; }  // LzzBlock bits, union over all terms
  /// Those of lzzBlocks() that terms may fill off their diagonal (the others: selection terms only)
  unsigned lzzDenseBlocks() const { return lzz_dense_blocks_; }

  /// Total cost; stores every term's residual in s.r.
  double calc(CostScratch& s, const MultibodyData& d, ConstVecRef x, ConstVecRef u) const;
  /// Whether s can serve this stack (capacities).
  bool fits(const CostScratch& s) const;
  /// Adds scale times the gradient and the Gauss-Newton Hessian of the total cost (after calc at
  /// the same point) in z = (dx, du): Lz (ndx + nu), Lzz ((ndx + nu)^2, upper triangle only, in
  /// the blocks of lzzBlocks()). The caller zeroes them first and mirrors Lzz's diagonal blocks
  /// if it needs them full. A term whose activation has zero derivatives at the point (a barrier
  /// inside its bounds) is skipped: its residual's derivatives are not evaluated.
  void calcDiff(CostScratch& s, const MultibodyData& d, ConstVecRef x, ConstVecRef u, double scale, VecMap Lz,
                MatMap Lzz) const;

 private:
  Cost& get(const std::string& name);
  int ndx_, nu_;
  std::vector<Cost> terms_;
  unsigned lzz_blocks_ = 0, lzz_dense_blocks_ = 0;
};

}  // namespace runtime
