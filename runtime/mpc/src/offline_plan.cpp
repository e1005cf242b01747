#include "mpc/offline_plan.hpp"

#include <algorithm>
#include <memory>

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

}  // namespace

Plan solveOffline(const TaskModels& m, const PlanOptions& options) {
  auto problem = std::make_shared<runtime::ShootingProblem>(m.x0, m.running, m.terminal.back(), m.nuMax());
  const int T = problem->T();
  runtime::SolverOptions so;
  so.threads = options.threads;
  so.th_stop = options.th_stop;
  so.th_stepinc = options.th_stepinc;
  so.stats_capacity = options.max_iter + 1;
  Plan plan;
  plan.result.iterations = 0;

  // Stage 1, FDDP (torque limits as the cost's soft barrier) from the start state everywhere and
  // the quasi-static torques of each node's contact set. Box-FDDP cannot start there: clamping
  // the single-support quasi-static torques (above the leg joints' limits at half_sitting) opens
  // gaps of several rad/s its line search did not recover from.
  runtime::SolverFDDP fddp(problem, so);
  const std::vector<Eigen::VectorXd> xs0(T + 1, m.x0);
  fddp.setCandidate(xs0, m.u_guess, false);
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

Plan resolveFrom(const TaskModels& m, const Plan& plan, int i_from, const PlanOptions& options) {
  const int N = static_cast<int>(m.running.size());
  const std::vector<std::shared_ptr<const runtime::ActionModel>> rest(m.running.begin() + i_from, m.running.end());
  auto problem = std::make_shared<runtime::ShootingProblem>(plan.xs[i_from], rest, m.terminal.back(), m.nuMax());
  runtime::SolverOptions so;
  so.threads = options.threads;
  so.th_stop = options.th_stop;
  so.th_stepinc = options.th_stepinc;
  so.stats_capacity = options.max_iter + 1;
  std::unique_ptr<runtime::SolverFDDP> solver = options.box ? std::make_unique<runtime::SolverBoxFDDP>(problem, so)
                                                            : std::make_unique<runtime::SolverFDDP>(problem, so);
  solver->setCandidate({plan.xs.begin() + i_from, plan.xs.end()}, {plan.us.begin() + i_from, plan.us.end()}, true);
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
                          int i_from, double t_from, const PlanOptions& options, double visual_ramp_s) {
  ReSolve r{buildTaskModels(task, {.torque_limits = options.box,
                                   .robot = std::move(robot),
                                   .resolve_from_s = t_from,
                                   .visual_ramp_s = visual_ramp_s,
                                   .resolved_plan = {plan.xs, plan.us}}),
            {}};
  r.plan = resolveFrom(r.models, plan, i_from, options);
  return r;
}

}  // namespace mpc
