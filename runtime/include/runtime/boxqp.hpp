#pragma once
// Box-constrained QP by projected Newton (Bertsekas 1982; the solver of Tassa, Mansard, Todorov,
// "Control-limited differential dynamic programming", ICRA 2014):
//
//   min_x 0.5 x^T H x + q^T x   s.t.  lb <= x <= ub,   H (n x n) symmetric positive definite.
//
// Each iteration splits the variables into clamped (at a bound with the gradient pushing out)
// and free ones, takes a Newton step on the free subspace and a projected backtracking line
// search (Armijo). On exit the free set and the Cholesky factor of H_ff at the solution are kept,
// so that the caller can form the feedback gains on the free subspace (solveFree).
//
// All buffers are sized for n_max at construction; solve() never allocates.
#include <Eigen/Cholesky>

#include "runtime/types.hpp"

namespace runtime {

enum class BoxQPStatus { Converged, MaxIterations, NotPositiveDefinite, LineSearchFailed };

struct BoxQPOptions {
  int max_iter = 100;
  double th_grad = 1e-10;      // stop when ||g_free||_inf < th_grad
  double th_step = 1e-12;      // stop when the line search step is below this
  double armijo = 0.1;
  double bound_tol = 0.0;      // a variable within bound_tol of a bound counts as at the bound
};

class BoxQP {
 public:
  explicit BoxQP(int n_max, const BoxQPOptions& opt = {});

  /// x: in the warm start (projected onto the box), out the solution (n). Sizes of H, q, lb, ub,
  /// x must agree (n <= n_max).
  BoxQPStatus solve(ConstMatRef H, ConstVecRef q, ConstVecRef lb, ConstVecRef ub, VecRef x);

  int nFree() const { return n_free_; }
  const int* freeIndices() const { return free_idx_.data(); }  // nFree() entries
  /// Solves H_ff Y = B in place; B has nFree() rows (H_ff at the returned solution).
  template <class Derived>
  void solveFree(Eigen::MatrixBase<Derived>& B) const {
    const ConstMatMap L(chol_.data(), n_free_, n_free_);
    L.triangularView<Eigen::Lower>().solveInPlace(B);
    L.transpose().triangularView<Eigen::Upper>().solveInPlace(B);
  }
  /// H_ff^-1 at the returned solution (nFree() x nFree()): the gains on the free subspace are
  /// then one GEMM, faster than two triangular solves with ndx right-hand sides.
  void invertFree(MatRef Hinv);
  int iterations() const { return iter_; }

 private:
  bool factorFree(ConstMatRef H);  // H_ff -> chol_ (lower), false if not positive definite
  void computeFreeSet(ConstVecRef x, ConstVecRef lb, ConstVecRef ub);

  BoxQPOptions opt_;
  int n_max_;
  int n_free_ = 0;
  int iter_ = 0;
  Eigen::VectorXi free_idx_;
  VectorXd g_, dx_, x_try_, gf_;
  VectorXd chol_;  // n_max^2 storage, viewed as (n_free x n_free)
  VectorXd linv_;  // n_max^2 storage: L^-1 of invertFree
};

}  // namespace runtime
