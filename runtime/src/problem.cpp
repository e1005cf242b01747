#include "runtime/problem.hpp"

#include <algorithm>
#include <stdexcept>

#include "runtime/thread_pool.hpp"

namespace runtime {

ShootingProblem::ShootingProblem(const VectorXd& x0, std::vector<std::shared_ptr<const ActionModel>> running,
                                 std::shared_ptr<const ActionModel> terminal, int nu_max)
    : x0_(x0), running_(std::move(running)), terminal_(std::move(terminal)) {
  if (!terminal_) throw std::invalid_argument("ShootingProblem: null terminal model");
  if (running_.empty()) throw std::invalid_argument("ShootingProblem: no running node");
  if (terminal_->nu() != 0) throw std::invalid_argument("ShootingProblem: terminal model must have nu = 0");
  nx_ = terminal_->nx();
  ndx_ = terminal_->ndx();
  if (x0_.size() != nx_) throw std::invalid_argument("ShootingProblem: x0 has the wrong size");
  int largest = 0;
  for (const auto& m : running_) {
    if (!m) throw std::invalid_argument("ShootingProblem: null running model");
    if (m->nx() != nx_ || m->ndx() != ndx_) throw std::invalid_argument("ShootingProblem: state dimensions differ");
    largest = std::max(largest, m->nu());
  }
  nu_max_ = nu_max < 0 ? largest : nu_max;
  if (nu_max_ < largest) throw std::invalid_argument("ShootingProblem: nu_max smaller than a model's nu");
  running_data_.reserve(running_.size());
  for (const auto& m : running_) {
    running_data_.push_back(m->createData(nu_max_));
    running_data_.back()->setNu(m->nu());
  }
  terminal_data_ = terminal_->createData(0);
  terminal_data_->setNu(0);
  spare_running_ = running_.front()->createData(nu_max_);
  spare_terminal_ = terminal_->createData(0);
  spare_terminal_->setNu(0);
  has_spare_ = std::all_of(running_.begin(), running_.end(),
                           [&](const auto& m) { return m->checkData(*spare_running_); });
  T_ = static_cast<int>(running_.size());
}

ProblemStatus ShootingProblem::setNode(int t, const std::shared_ptr<const ActionModel>& m) {
  if (t < 0 || t >= TMax()) return ProblemStatus::BadIndex;
  if (!m || m->nx() != nx_ || m->ndx() != ndx_ || m->nu() > nu_max_ || !m->checkData(*running_data_[t]))
    return ProblemStatus::BadModel;
  running_[t] = m;
  running_data_[t]->setNu(m->nu());
  has_spare_ = has_spare_ && m->checkData(*spare_running_);
  return ProblemStatus::Ok;
}

ProblemStatus ShootingProblem::setTerminal(const std::shared_ptr<const ActionModel>& m) {
  if (!m || m->nx() != nx_ || m->ndx() != ndx_ || m->nu() != 0 || !m->checkData(*terminal_data_))
    return ProblemStatus::BadModel;
  terminal_ = m;
  has_spare_ = has_spare_ && m->checkData(*spare_terminal_);
  return ProblemStatus::Ok;
}

ProblemStatus ShootingProblem::setHorizon(int T) {
  if (T < 1 || T > TMax()) return ProblemStatus::BadHorizon;
  T_ = T;
  return ProblemStatus::Ok;
}

void ShootingProblem::evaluateNode(int t, const std::vector<VectorXd>& xs, const std::vector<VectorXd>& us,
                                   EvalMode mode) {
  const bool with_calc = mode != EvalMode::DiffOnly;
  const bool with_diff = mode != EvalMode::Calc;
  if (t < T_) {
    const ActionModel& m = *running_[t];
    ActionData& d = *running_data_[t];
    const auto u = us[t].head(m.nu());
    if (with_calc) m.calc(d, xs[t], u);
    if (with_diff) m.calcDiff(d, xs[t], u);
  } else {
    if (with_calc) terminal_->calc(*terminal_data_, xs[T_], u_empty_);
    if (with_diff) terminal_->calcDiff(*terminal_data_, xs[T_], u_empty_);
  }
}

const ActionData& ShootingProblem::calc(int t, ConstVecRef x, ConstVecRef u, bool spare) {
  const bool terminal = t == T_;
  const ActionModel& m = terminal ? *terminal_ : *running_[t];
  ActionData& d = spare ? (terminal ? *spare_terminal_ : *spare_running_)
                        : (terminal ? *terminal_data_ : *running_data_[t]);
  if (spare) d.setNu(m.nu());
  m.calc(d, x, u);
  return d;
}

double ShootingProblem::evaluate(const std::vector<VectorXd>& xs, const std::vector<VectorXd>& us,
                                 ThreadPool& pool, EvalMode mode) {
  // Items 0..T-1 are the running nodes, item T the terminal node.
  auto node = [&](int t) { evaluateNode(t, xs, us, mode); };
  pool.parallelFor(T_ + 1, node);
  double cost = 0.0;
  for (int t = 0; t < T_; ++t) cost += running_data_[t]->cost;
  return cost + terminal_data_->cost;
}

}  // namespace runtime
