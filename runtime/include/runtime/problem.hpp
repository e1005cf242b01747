#pragma once
// The shooting problem: x0, T running nodes and a terminal node.
//
// Sized once: T_max running slots (each with its data created for nu_max) and the terminal node.
// At run time the horizon T <= T_max and the model bound to each node can change (setHorizon,
// setNode) without allocation, provided the node's data can serve the new model
// (ActionModel::checkData): models of one robot normally share a data type sized for the largest
// contact set, so any of them can take over any node.
#include <memory>
#include <vector>

#include "runtime/action.hpp"
#include "runtime/types.hpp"

namespace runtime {

class ThreadPool;

enum class ProblemStatus { Ok, BadIndex, BadModel, BadHorizon };

/// What ShootingProblem::evaluate runs on every node.
enum class EvalMode {
  Calc,      // calc only
  CalcDiff,  // calc then calcDiff
  DiffOnly,  // calcDiff only: the data already holds calc at the same (x, u)
};

class ShootingProblem {
 public:
  /// running: the T_max running models (T = T_max initially); nu_max < 0 means the largest nu of
  /// the given models. Throws std::invalid_argument on inconsistent dimensions (set-up time).
  ShootingProblem(const VectorXd& x0, std::vector<std::shared_ptr<const ActionModel>> running,
                  std::shared_ptr<const ActionModel> terminal, int nu_max = -1);

  int T() const { return T_; }
  int TMax() const { return static_cast<int>(running_.size()); }
  int nx() const { return nx_; }
  int ndx() const { return ndx_; }
  int nuMax() const { return nu_max_; }
  int nu(int t) const { return running_[t]->nu(); }
  const StateSpace& state() const { return terminal_->state(); }

  const VectorXd& x0() const { return x0_; }
  void setX0(ConstVecRef x0) { x0_ = x0; }

  /// Re-binds node t (0 <= t < T_max) to model m; no allocation.
  ProblemStatus setNode(int t, const std::shared_ptr<const ActionModel>& m);
  ProblemStatus setTerminal(const std::shared_ptr<const ActionModel>& m);
  /// Active horizon, 1 <= T <= T_max.
  ProblemStatus setHorizon(int T);

  const ActionModel& runningModel(int t) const { return *running_[t]; }
  ActionData& runningData(int t) { return *running_data_[t]; }
  const ActionData& runningData(int t) const { return *running_data_[t]; }
  const ActionModel& terminalModel() const { return *terminal_; }
  ActionData& terminalData() { return *terminal_data_; }
  const ActionData& terminalData() const { return *terminal_data_; }

  /// Evaluates every node at (xs[t], us[t].head(nu_t)) over the pool; xs has T+1 entries (nx),
  /// us T entries of capacity >= nu_max. Returns the total cost (from the data for DiffOnly),
  /// summed serially in node order, so it is the same for any thread count.
  double evaluate(const std::vector<VectorXd>& xs, const std::vector<VectorXd>& us, ThreadPool& pool,
                  EvalMode mode);
  /// One node of evaluate: running node t < T or, for t == T, the terminal node.
  void evaluateNode(int t, const std::vector<VectorXd>& xs, const std::vector<VectorXd>& us, EvalMode mode);
  /// calc of node t (as evaluateNode) at (x, u) into the node's data or, with spare, into the
  /// problem's spare data (a second line-search trial running concurrently); returns that data.
  const ActionData& calc(int t, ConstVecRef x, ConstVecRef u, bool spare);
  /// Whether every bound model fits the spare data (created by the first running model and the
  /// terminal one); a model bound later that does not fit it turns it off.
  bool hasSpareData() const { return has_spare_; }

 private:
  VectorXd x0_;
  int nx_, ndx_, nu_max_;
  int T_;
  std::vector<std::shared_ptr<const ActionModel>> running_;
  std::vector<std::unique_ptr<ActionData>> running_data_;
  std::shared_ptr<const ActionModel> terminal_;
  std::unique_ptr<ActionData> terminal_data_;
  std::unique_ptr<ActionData> spare_running_, spare_terminal_;
  bool has_spare_ = false;
  VectorXd u_empty_;  // size 0, for the terminal node
};

}  // namespace runtime
