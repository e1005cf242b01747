#include "mpc/offline_plan.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace mpc {

namespace {

// Copies the solver's trajectory and this stage's result and statistics into the plan.
void record(Plan& plan, const runtime::SolverFDDP& s, int T, const runtime::SolveResult& r) {
  plan.xs.resize(T + 1);
  plan.us.resize(T);
  for (int t = 0; t <= T; ++t) plan.xs[t] = s.xs(t);
  for (int t = 0; t < T; ++t) plan.us[t] = s.us(t);
  for (int i = 0; i < s.statsCount(); ++i) plan.stats.push_back(s.stats(i));
  const int iterations = plan.result.iterations + r.iterations;
  const double t_total = plan.result.t_total + r.t_total;
  plan.result = r;
  plan.result.iterations = iterations;
  plan.result.t_total = t_total;
}

// The task with nodes k times further apart.
Task withCoarserNodes(const Task& task, int k) {
  Task coarse = task;
  coarse.dt = task.dt * k;
  return coarse;
}

// The nodes of a coarser timeline of the same task (dt a multiple of the fine one's), matched by
// time to the fine nodes, and the resampling of a plan between the two.
class CoarseNodes {
 public:
  CoarseNodes(const Timeline& fine, const Timeline& coarse, double t_from) : fine_(fine), coarse_(coarse) {
    fine_of_.resize(coarse.size() + 1);
    for (int c = 0; c < coarse.size(); ++c) fine_of_[c] = fineNodeAt(coarse.node(c));
    fine_of_[coarse.size()] = fine.size();
    from_ = coarse.indexAt(t_from - kTimeTolerance);
    if (from_ < coarse.size() && coarse.node(from_).impulse) ++from_;
    if (from_ >= coarse.size()) throw std::invalid_argument("coarse solve: t_from is at the task's end");
  }

  int from() const { return from_; }  // the first coarse node at or after t_from

  /// plan (on the fine nodes) at the coarse nodes' times.
  Plan subsample(const Plan& plan) const {
    Plan out;
    for (int c = 0; c <= coarse_.size(); ++c) out.xs.push_back(plan.xs[fine_of_[c]]);
    for (int c = 0; c < coarse_.size(); ++c) out.us.push_back(plan.us[fine_of_[c]]);
    return out;
  }

  /// fine_plan with its nodes from the re-solve's start on taken from coarse_plan: states
  /// interpolated on the manifold between coarse nodes, each coarse control held over its period.
  Plan resample(const runtime::StateMultibody& state, const Plan& coarse_plan, const Plan& fine_plan) const {
    Plan out = fine_plan;
    Eigen::VectorXd dx(state.ndx());
    const double period = coarse_.dt();
    for (int c = from_; c < coarse_.size(); ++c) {
      state.difference(coarse_plan.xs[c], coarse_plan.xs[c + 1], dx);
      out.xs[fine_of_[c]] = coarse_plan.xs[c];
      for (int j = fine_of_[c] + 1; j < fine_of_[c + 1]; ++j) {
        out.xs[j].resize(state.nx());
        state.integrate(coarse_plan.xs[c], (fine_.node(j).t - coarse_.node(c).t) / period * dx, out.xs[j]);
      }
      for (int j = fine_of_[c]; j < fine_of_[c + 1]; ++j) out.us[j] = coarse_plan.us[c];
    }
    out.xs.back() = coarse_plan.xs.back();
    return out;
  }

 private:
  static constexpr double kTimeTolerance = 1e-6;  // s, node times sum dt's: equal up to rounding

  int fineNodeAt(const NodeRef& n) const {
    int j = fine_.indexAt(n.t - kTimeTolerance);
    if (!n.impulse && j < fine_.size() && fine_.node(j).impulse) ++j;
    if (j >= fine_.size() || std::abs(fine_.node(j).t - n.t) > kTimeTolerance || fine_.node(j).impulse != n.impulse)
      throw std::invalid_argument("coarse solve: no node of the task at " + std::to_string(n.t) +
                                  " s (its phases must last multiples of the coarse dt)");
    return j;
  }

  const Timeline& fine_;
  const Timeline coarse_;
  std::vector<int> fine_of_;  // per coarse node (and the end): the fine node at its time
  int from_ = 0;
};

// The largest gap (infinity norm of f(x_t, u_t) (-) x_t+1) of plan on m's nodes from i_from on.
double maxGap(const TaskModels& m, const Plan& plan, int i_from) {
  double gap = 0;
  Eigen::VectorXd defect(m.state->ndx());
  for (int t = i_from; t < static_cast<int>(m.running.size()); ++t) {
    const auto data = m.running[t]->createData(m.nuMax());
    m.running[t]->calc(*data, plan.xs[t], plan.us[t]);
    m.state->difference(plan.xs[t + 1], data->xnext, defect);
    gap = std::max(gap, defect.lpNorm<Eigen::Infinity>());
  }
  return gap;
}

// The solver's options for a plan's solve (stats for every iteration).
runtime::SolverOptions solverOptions(const PlanOptions& options) {
  runtime::SolverOptions so;
  so.threads = options.threads;
  so.th_stop = options.th_stop;
  so.th_stepinc = options.th_stepinc;
  so.stats_capacity = options.max_iter + 1;
  return so;
}

// Both stages of the offline solve from the candidate (xs, us), feasible on m's dynamics or not.
Plan solveStages(const TaskModels& m, const PlanOptions& options, const std::vector<Eigen::VectorXd>& xs,
                 const std::vector<Eigen::VectorXd>& us, bool feasible) {
  auto problem = std::make_shared<runtime::ShootingProblem>(m.x0, m.running, m.terminal.back(), m.nuMax());
  const int T = problem->T();
  const runtime::SolverOptions so = solverOptions(options);
  Plan plan;
  plan.result.iterations = 0;

  // Stage 1, FDDP (torque limits as the cost's soft barrier). Box-FDDP cannot start from the
  // standing start: clamping the single-support quasi-static torques (above the leg joints'
  // limits at half_sitting) opens gaps of several rad/s its line search did not recover from.
  runtime::SolverFDDP fddp(problem, so);
  fddp.setCandidate(xs, us, feasible);
  const runtime::SolveResult r1 = fddp.solve(options.max_iter);
  record(plan, fddp, T, r1);
  plan.stage1_iterations = r1.iterations;
  if (!options.box || r1.status == runtime::SolverStatus::NumericalFailure) return plan;

  // Stage 2, box-FDDP with the hard torque limits, warm-started from stage 1 (the soft barrier's
  // small violations are clamped).
  runtime::SolverBoxFDDP box(problem, so);
  box.setCandidate(plan.xs, plan.us, false);
  const runtime::SolveResult r2 = box.solve(std::max(1, options.max_iter - r1.iterations));
  record(plan, box, T, r2);
  return plan;
}

}  // namespace

Plan solveOffline(const TaskModels& m, const PlanOptions& options) {
  // From the start state everywhere and the quasi-static torques of each node's contact set.
  return solveStages(m, options, std::vector<Eigen::VectorXd>(m.running.size() + 1, m.x0), m.u_guess, false);
}

int coarseIterations(const Plan& plan) {
  int n = 0;
  for (const CoarseLevel& l : plan.coarse_levels) n += l.iterations;
  return n;
}

Plan solveCoarseToFine(const Task& task, const TaskModels& m, const PlanOptions& options, int coarsening) {
  if (coarsening <= 1) return solveOffline(m, options);
  // The levels' coarsenings, coarsest first: 4 gives {4, 2}, 6 {6, 3}, 5 {5}.
  std::vector<int> levels{coarsening};
  while (levels.back() % 2 == 0 && levels.back() > 2) levels.push_back(levels.back() / 2);
  PlanOptions coarse_options = options;
  coarse_options.box = false;
  coarse_options.th_stop = options.coarse_th_stop;
  const auto modelsAt = [&](int k) {
    return buildTaskModels(withCoarserNodes(task, k), {.torque_limits = options.box, .robot = m.robot});
  };
  TaskModels coarser = modelsAt(levels[0]);
  Plan previous = solveOffline(coarser, coarse_options);
  std::vector<CoarseLevel> done{{coarser.timeline.dt(), previous.result.iterations, previous.result.t_total}};
  // previous (on coarser's nodes) resampled onto models' nodes and solved there.
  const auto refine = [&](const TaskModels& models, const PlanOptions& o) {
    Plan on_nodes;
    on_nodes.xs.resize(models.running.size() + 1);
    on_nodes.us.resize(models.running.size());
    const Plan resampled = CoarseNodes(models.timeline, coarser.timeline, 0.0).resample(*models.state, previous, on_nodes);
    return solveStages(models, o, resampled.xs, resampled.us, false);
  };
  for (std::size_t l = 1; l < levels.size(); ++l) {
    TaskModels finer = modelsAt(levels[l]);
    previous = refine(finer, coarse_options);
    done.push_back({finer.timeline.dt(), previous.result.iterations, previous.result.t_total});
    coarser = std::move(finer);
  }
  Plan plan = refine(m, options);
  for (const CoarseLevel& l : done) plan.result.t_total += l.solve_time_s;
  plan.coarse_levels = std::move(done);
  return plan;
}

Plan resolveFrom(const TaskModels& m, const Plan& plan, int i_from, const PlanOptions& options,
                 bool warm_start_feasible) {
  const int N = static_cast<int>(m.running.size());
  const std::vector<std::shared_ptr<const runtime::ActionModel>> rest(m.running.begin() + i_from, m.running.end());
  auto problem = std::make_shared<runtime::ShootingProblem>(plan.xs[i_from], rest, m.terminal.back(), m.nuMax());
  const runtime::SolverOptions so = solverOptions(options);
  std::unique_ptr<runtime::SolverFDDP> solver = options.box ? std::make_unique<runtime::SolverBoxFDDP>(problem, so)
                                                            : std::make_unique<runtime::SolverFDDP>(problem, so);
  solver->setCandidate({plan.xs.begin() + i_from, plan.xs.end()}, {plan.us.begin() + i_from, plan.us.end()},
                       warm_start_feasible);
  Plan out;
  out.result = solver->solve(options.max_iter);
  out.xs = plan.xs;
  out.us = plan.us;
  for (int t = 0; t <= N - i_from; ++t) out.xs[i_from + t] = solver->xs(t);
  for (int t = 0; t < N - i_from; ++t) out.us[i_from + t] = solver->us(t);
  for (int i = 0; i < solver->statsCount(); ++i) out.stats.push_back(solver->stats(i));
  return out;
}

ReSolve resolveForTargets(const Task& task, std::shared_ptr<const runtime::RobotBinding> robot, const Plan& plan,
                          const Eigen::Vector3d& targets_moved_by, int i_from, double t_from,
                          const PlanOptions& options, const ReSolveOptions& resolve) {
  const auto modelsOf = [&](const Task& t, const Plan& held) {
    return buildTaskModels(t, {.torque_limits = options.box,
                               .robot = robot,
                               .resolve_from_s = t_from,
                               .visual_ramp_s = resolve.visual_ramp_s,
                               .resolved_plan = {held.xs, held.us},
                               .targets_moved_by = targets_moved_by});
  };
  ReSolve r{modelsOf(task, plan), {}};
  if (resolve.coarsening <= 1) {
    r.plan = resolveFrom(r.models, plan, i_from, options);
    return r;
  }
  const Task coarse_task = withCoarserNodes(task, resolve.coarsening);
  const CoarseNodes coarse(r.models.timeline, Timeline(coarse_task, r.models.start), t_from);
  const Plan plan_on_coarse_nodes = coarse.subsample(plan);
  const TaskModels coarse_models = modelsOf(coarse_task, plan_on_coarse_nodes);
  const Plan solved = resolveFrom(coarse_models, plan_on_coarse_nodes, coarse.from(), options, false);
  r.plan = coarse.resample(*r.models.state, solved, plan);
  r.plan.result = solved.result;
  r.plan.result.gap = maxGap(r.models, r.plan, i_from);  // on the task's nodes, not the coarse ones
  r.plan.stats = solved.stats;
  return r;
}

}  // namespace mpc
