#pragma once
// Feasibility-driven DDP (Mastalli et al., "Crocoddyl", ICRA 2020; the algorithm of Crocoddyl's
// SolverFDDP, re-implemented here) and its box-constrained variant (SolverBoxFDDP, projected
// Newton on Quu as in Tassa et al. 2014 / Crocoddyl's BoxFDDP).
//
// Multiple shooting: the warm start (xs, us) need not be a rollout. The gaps
//   fs[0] = x0 (-) xs[0],   fs[t+1] = f(xs[t], us[t]) (-) xs[t+1]
// enter the backward pass (Vx[t] += Vxx[t] fs[t]) and the forward pass
//   xs_try[t] = xnext (+) (alpha - 1) fs[t],   us_try[t] = us[t] + alpha k[t] + K[t] (xs_try[t] (-) xs[t])
// so a full step (alpha = 1) closes every gap; after it the trajectory is feasible. The expected
// improvement and the acceptance test follow FDDP (gap-aware dV_exp, a cost increase is accepted
// when it buys gap reduction). Levenberg regularisation (on the Quu diagonal and the Vxx
// diagonal) grows on a failed Cholesky of Quu or a failed line search and shrinks on a good step.
//
// Backward pass per node (z = (dx, du), nz = ndx + nu): Z = Vxx' [Fx Fu] (ndx^2 nz), then only
// the upper triangle of Q = Lzz + [Fx Fu]^T Z (nz^2 ndx / 2), Cholesky U^T U = Quu, the explicit
// Quu^-1 = U^-1 U^-T, K = -Quu^-1 Qux, and the upper triangle of Vxx = Qxx + Qxu K: about 1.1 M
// multiply-adds per node at TALOS sizes instead of 1.6 M for the textbook sequence of products.
// A node whose data is `structured` (semi-implicit Euler, see ActionData) gets Q from two
// products with the nv x nz block D instead (~0.53 M multiply-adds for Q instead of 1.07 M).
// Box-FDDP keeps the short Vxx update: its K is the Newton gain on the free controls, for which
// K^T Qux + K^T Quu K cancels (0.45 M multiply-adds less per node than the update for any gain).
//
// Sign convention: du = k + K dx (feedback policy u = us[t] + K[t] (x (-) xs[t])), k = -Quu^-1 Qu,
// K = -Quu^-1 Qux (Crocoddyl stores the opposite signs).
//
// Real time: every buffer is sized at construction for T_max nodes and nu_max controls; solve()
// allocates nothing, throws nothing and reports a SolverStatus. Node derivatives (calc/calcDiff)
// run over a persistent thread pool; the backward pass is serial and exact. calcDiff and the
// backward pass overlap: the pool evaluates the nodes in descending order and the caller runs the
// backward step of node t as soon as node t's derivatives are written (evaluating nodes itself
// while it waits), so on one thread each node's derivatives are still in cache when its step
// reads them, and on two the worker's calcDiff runs behind the serial backward pass.
//
// After solve() returns, the derivatives, gaps, Riccati gains and value function are those of
// the returned trajectory: every solve ends with a derivative evaluation and a backward pass at
// the last accepted iterate (that is also the convergence test), so (us, K) is a policy about xs.
// With SolverOptions::final_backward = false, a solve that runs out of iterations stops after
// its last line search instead: (xs, us) is the new iterate and K is the previous one's gains
// (as Crocoddyl's solve returns them), which saves one evaluation and one backward pass per
// receding-horizon replan.
#include <atomic>
#include <chrono>
#include <memory>
#include <vector>

#include "runtime/boxqp.hpp"
#include "runtime/problem.hpp"
#include "runtime/thread_pool.hpp"
#include "runtime/types.hpp"

namespace runtime {

enum class SolverStatus {
  Ok,                   // setCandidate / rollout succeeded (never returned by solve)
  Converged,            // feasible and sum_t ||Qu_t||^2 < th_stop (free subspace for box)
  MaxIterations,        // max_iter steps taken without convergence
  DeadlineReached,      // the deadline passed before convergence
  RegularizationLimit,  // regularisation reached reg_max (Quu never positive definite / no step)
  NumericalFailure,     // non-finite cost or derivatives at the current iterate
  InvalidArgument,      // warm start of the wrong size
};

const char* toString(SolverStatus s);

struct SolverOptions {
  int threads = 1;                  // threads of the calc/calcDiff pool (caller included)
  int stats_capacity = 256;         // iterations with a recorded IterationStats
  double reg_init = 1e-9;           // regularisation at the start of every solve
  bool reg_keep = false;            // start from the previous solve's final value instead
  double reg_min = 1e-9;            // floor (decrease and first increase)
  double reg_max = 1e9;
  double reg_increase = 10.0;
  double reg_decrease = 10.0;
  double th_stop = 1e-9;            // on sum_t ||Qu_t||^2
  double th_gaptol = 1e-9;          // gaps max-norm at or below this count as feasible
  double th_grad = 1e-12;           // accept a descent step when the expected first-order gain is below, in magnitude
  double th_acceptstep = 0.1;       // dV > th_acceptstep dV_exp (descent direction)
  double th_acceptnegstep = 2.0;    // dV > th_acceptnegstep dV_exp (dV_exp < 0: gap reduction)
  double th_stepdec = 0.5;          // decrease the regularisation after a step alpha > this
  double th_stepinc = 0.01;         // increase it after a step alpha <= this (or no step)
  int n_alphas = 10;                // alphas 1, 1/2, ..., 2^-(n_alphas-1)
  bool final_backward = true;       // after the last iteration: derivatives and gains at its iterate
};

// The line search's acceptance test of a trial step with actual cost decrease dV, predicted
// decrease dV_exp and first-order prediction d1. A descent step (dV_exp >= 0) must gain a fraction
// th_acceptstep of the prediction (or the gradient be negligible); a step that trades cost for
// closed gaps (dV_exp < 0) may lose at most th_acceptnegstep times the predicted loss.
bool acceptsStep(const SolverOptions& o, double dV, double dV_exp, double d1);

struct IterationStats {
  // calcDiff overlaps the first backward pass: t_calc_diff + t_backward is their wall time.
  double t_calc_diff = 0;  // s, derivative evaluation (calc, gaps, calcDiff) outside backward steps
  double t_backward = 0;   // s, backward steps, including retries after a failed Cholesky
  double t_forward = 0;    // s, forward passes of the line search
  int backward_attempts = 0;
  int line_search_trials = 0;  // forward passes run (alphas tried)
  bool accepted = false;
  double alpha = 0;        // accepted step (0: none)
  double cost = 0;         // cost before the step
  double stop = 0;         // sum_t ||Qu_t||^2 before the step
  double gap = 0;          // max_t ||fs_t||_inf before the step
  double reg = 0;          // regularisation of the (last) backward pass
  double dV = 0, dV_exp = 0;
};

struct SolveResult {
  SolverStatus status = SolverStatus::MaxIterations;
  int iterations = 0;      // line searches run (steps accepted or not)
  double cost = 0;
  double stop = 0;
  double gap = 0;
  bool feasible = false;
  double t_total = 0;      // s
};

class SolverFDDP {
 public:
  using Clock = std::chrono::steady_clock;

  explicit SolverFDDP(std::shared_ptr<ShootingProblem> problem, const SolverOptions& options = {});
  virtual ~SolverFDDP() = default;
  SolverFDDP(const SolverFDDP&) = delete;
  SolverFDDP& operator=(const SolverFDDP&) = delete;

  ShootingProblem& problem() { return *problem_; }
  const SolverOptions& options() const { return opt_; }
  SolverOptions& options() { return opt_; }  // change between solves only (threads: fixed)

  /// Warm start. xs: T+1 states (nx) or empty (x0 everywhere); us: T controls (nu_t) or empty
  /// (zeros). is_feasible: xs is known to be the rollout of us from x0 (gaps forced to zero).
  SolverStatus setCandidate(const std::vector<VectorXd>& xs, const std::vector<VectorXd>& us,
                            bool is_feasible = false);
  /// Replaces xs by the rollout of the current us from x0 (feasible warm start).
  SolverStatus rollout();
  /// Receding horizon: drops the first n nodes of (xs, us, k, K) and repeats the last ones at the
  /// tail (pointer swaps, no allocation). The trajectory is then treated as infeasible.
  void shift(int n);
  /// Forgets the last solve's feedforward steps k (box-FDDP warm-starts its QPs from them), so
  /// that a solve from the same start repeats a fresh solver's to the bit. No allocation.
  void clearSteps() {
    for (auto& k : k_) k.setZero();
  }

  /// Runs up to max_iter FDDP iterations from the current candidate. Never allocates or throws.
  SolveResult solve(int max_iter, Clock::time_point deadline = Clock::time_point::max());

  // Results (valid after solve(); sizes of the active horizon T and of each node's nu).
  const VectorXd& xs(int t) const { return xs_[t]; }                                      // (nx)
  ConstVecMap us(int t) const { return ConstVecMap(us_[t].data(), problem_->nu(t)); }     // (nu_t)
  ConstMatMap K(int t) const { return ConstMatMap(K_[t].data(), problem_->nu(t), ndx_); }  // (nu_t x ndx)
  ConstVecMap k(int t) const { return ConstVecMap(k_[t].data(), problem_->nu(t)); }       // (nu_t)
  const VectorXd& Vx(int t) const { return Vx_[t]; }                                      // (ndx)
  const MatrixXd& Vxx(int t) const { return Vxx_[t]; }                                    // (ndx x ndx)
  const VectorXd& fs(int t) const { return fs_[t]; }                                      // (ndx)
  ConstVecMap Qu(int t) const { return ConstVecMap(Qu_[t].data(), problem_->nu(t)); }     // (nu_t)
  /// Mutable warm-start access (no allocation): state t (nx) and control t (nu_t).
  VectorXd& xsMutable(int t) { return xs_[t]; }
  VecMap usMutable(int t) { return VecMap(us_[t].data(), problem_->nu(t)); }
  bool isFeasible() const { return is_feasible_; }
  void setFeasible(bool f) { is_feasible_ = f; }
  double cost() const { return cost_; }
  double regularization() const { return reg_; }

  int statsCount() const { return n_stats_; }
  const IterationStats& stats(int i) const { return stats_[i]; }

 protected:
  enum class GainResult { Failed, Exact, FreeSubspace };
  /// Gains of node t from Qu_[t], Quu_, Qxu_ (already regularised). Exact: k and K are the
  /// unconstrained Newton gains; FreeSubspace: K is the Newton gain on a subspace of free
  /// controls (zero rows on the others) and k any step. Both give the short value-function
  /// update Vxx = Qxx + Qxu K (K^T Qux + K^T Quu K cancels on the free subspace).
  virtual GainResult computeGains(int t, double& stop_t);
  /// Projects a control of node t onto its admissible set (box-FDDP: the limits).
  virtual void projectControl(int /*t*/, VecRef /*u*/) const {}

  // Views of the backward-pass scratch for node t with nu controls: the Q-function Hessian
  // Q ((ndx+nu) x (ndx+nu), symmetric, regularised on the Quu diagonal) and its blocks.
  StridedMatMap QblockView(int offset, int rows, int cols, int nu) {
    return StridedMatMap(Q_.data() + offset, rows, cols, Eigen::OuterStride<>(ndx_ + nu));
  }
  StridedMatMap QxxView(int nu) { return QblockView(0, ndx_, ndx_, nu); }
  StridedMatMap QxuView(int nu) { return QblockView(ndx_ * (ndx_ + nu), ndx_, nu, nu); }
  StridedMatMap QuuView(int nu) { return QblockView(ndx_ + ndx_ * (ndx_ + nu), nu, nu, nu); }
  VecMap QuView(int t, int nu) { return VecMap(Qu_[t].data(), nu); }
  VecMap kView(int t, int nu) { return VecMap(k_[t].data(), nu); }
  MatMap KView(int t, int nu) { return MatMap(K_[t].data(), nu, ndx_); }

  std::shared_ptr<ShootingProblem> problem_;
  SolverOptions opt_;
  int nx_, ndx_, nu_max_, T_max_;

 private:
  bool backwardPass();
  void backwardTerminal();
  bool backwardStep(int t);  // false: Quu not positive definite or a non-finite value function
  /// calcDiff over the pool (the data holding calc at (xs, us)) and the first backward pass in
  /// one: see solve(). t_steps: time spent in backward steps.
  bool diffAndBackward(double& t_steps);
  void structuredQ(const ActionData& d, const MatrixXd& Vxx_p, const VectorXd& Vx_p, int nu);
  void computeGaps();
  // One line-search trial: the rollout for the step alpha and its expected improvement.
  struct Trial {
    std::vector<VectorXd> xs, us, dx;  // T_max + 1 states, T_max controls (nu_max + 1), T_max + 1 (ndx)
    VectorXd xnext, tmp, tmp2;         // (nx), (ndx), (ndx)
    double alpha = 0, cost = 0, d1 = 0, d2 = 0;
    bool finite = false;               // cost and states finite
  };
  void updateExpectedImprovement();
  void expectedImprovement(Trial& tr) const;
  /// Rollout of tr.alpha into tr, its calc into the nodes' data or the problem's spare data.
  bool forwardPass(Trial& tr, bool spare);
  /// FDDP's line search; the accepted trial, or nullptr.
  Trial* lineSearch(IterationStats& s);
  // The steps of one solve() iteration. EvalNeed: what the iteration must evaluate at its
  // iterate: calcDiff after an accepted step (its trial's calc is in the data, unless it ran on
  // the spare data), nothing after a rejected one.
  struct EvalNeed {
    bool any = true;
    EvalMode mode = EvalMode::CalcDiff;
  };
  /// Calc where needed, derivatives and gaps at (xs, us); on two threads the first backward
  /// pass too (backward_ok). false: a non-finite cost. Sets s.t_calc_diff and s.t_backward.
  bool evaluateIterate(const EvalNeed& need, IterationStats& s, bool& backward_ok);
  /// The backward pass (unless evaluateIterate ran it and ok), again with more regularisation
  /// until Quu factors; false at the regularisation limit.
  bool factorBackward(IterationStats& s, bool ok);
  /// Takes the accepted trial as the iterate (nullptr: keeps it) and sets what to evaluate next.
  void adoptStep(Trial* step, IterationStats& s, EvalNeed& need);
  void increaseRegularization();
  void decreaseRegularization();

  ThreadPool pool_;
  // ready_[t] == round_: node t's derivatives of the current diffAndBackward are written.
  std::unique_ptr<std::atomic<int>[]> ready_;
  int round_ = 0;
  // Trajectory: T_max + 1 states, T_max controls (capacity nu_max + 1).
  std::vector<VectorXd> xs_, us_;
  std::vector<VectorXd> fs_;           // (ndx) per node, T_max + 1
  std::vector<VectorXd> Vx_;           // (ndx) per node, T_max + 1
  std::vector<MatrixXd> Vxx_;          // (ndx x ndx) per node, T_max + 1
  std::vector<VectorXd> Qu_, k_, Quuk_;  // (nu) storage per node
  std::vector<VectorXd> K_;            // (nu x ndx) storage per node
  // Backward-pass scratch (serial); nz = ndx + nu.
  VectorXd Z_;       // (ndx x nz) Vxx' [Fx Fu]
  VectorXd Q_;       // (nz x nz)  Q-function Hessian
  VectorXd Qz_;      // (nz)       [Qx; Qu]
  VectorXd chol_;    // (nu x nu)  Cholesky factor U of Quu, then Quu^-1
  VectorXd Uinv_;    // (nu x nu)  U^-1
  VectorXd S_;       // scratch of structuredQ
  VectorXd tmp_ndx_;
  Trial trials_[2];  // trials_[1]: the concurrent one (two threads), on the spare data
  VectorXd u_empty_;

  std::vector<IterationStats> stats_;
  int n_stats_ = 0;
  bool is_feasible_ = false;
  double cost_ = 0, stop_ = 0, gap_ = 0;
  double reg_ = 0;
  double dg_ = 0, dq_ = 0;
};

/// Box-constrained FDDP: nodes whose model has control limits get their gains from a box QP on
/// (Quu, Qu) with bounds lb - us, ub - us (gains only on the free subspace, K = 0 on clamped
/// controls), and every trial control is clamped to the limits. Nodes without limits behave as
/// in FDDP. Warm-start controls are clamped by setCandidate.
class SolverBoxFDDP : public SolverFDDP {
 public:
  explicit SolverBoxFDDP(std::shared_ptr<ShootingProblem> problem, const SolverOptions& options = {});

 protected:
  GainResult computeGains(int t, double& stop_t) override;
  void projectControl(int t, VecRef u) const override;

 private:
  BoxQP qp_;
  VectorXd lb_, ub_;   // (nu) bounds on du
  VectorXd B_;         // (n_free x ndx) storage: -Qux on the free controls
  VectorXd Kf_;        // (n_free x ndx) storage: their gains
  VectorXd Hinv_;      // (n_free x n_free) storage: Quu^-1 on the free subspace
};

}  // namespace runtime
