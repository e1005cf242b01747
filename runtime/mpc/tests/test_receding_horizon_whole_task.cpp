// The receding-horizon controller on the whole paper task: replans along its offline plan never
// fail, the plan holds the hand on the table, a window planned before the touch-down keeps the hand
// above the table, and the reference's visual phase is re-solved for targets that moved.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "receding_horizon_fixtures.hpp"

using namespace rh_test;

// The whole paper task replayed as the measured state (2 mm / 2 mrad of noise), a replan every
// 30 ms with one DDP iteration, tracking the offline plan as talos_sim does: no solve may fail,
// and no accepted step may blow the window up (a line search once let through steps whose
// rollouts diverged: 5 failed replans and a window cost of 1e159 here).
TEST(RecedingHorizon, ReplansThroughTheWholePaperTaskWithoutAFailure) {
  const Fixture& w = wholeTask();
  const mpc::Task& task = w.task;
  const auto& models = w.models;
  const mpc::Plan& plan = w.plan;
  ASSERT_TRUE(plan.result.status == runtime::SolverStatus::Converged) << runtime::toString(plan.result.status);
  EXPECT_LE(plan.result.iterations, 90) << "81 with PlanOptions::th_stepinc 0.1 (73 before the hand's angular velocity "
                                           "and load ramp costs); 82 before the torque barrier moved inside the "
                                           "limits, 49 before the hand_contact weight went from 1e5 to 1e6";
  EXPECT_LE(plan.result.iterations - plan.stage1_iterations, 1)
      << "the FDDP stage ends inside the hard torque box, so the box stage has nothing to correct (13 iterations "
         "when the barrier sat at the limits)";
  const auto& m = *models;
  mpc::RecedingHorizonOptions o;
  o.horizon_s = 1.0;
  o.threads = 2;
  mpc::RecedingHorizonController ctrl(task, models, o);
  ctrl.setReference(std::make_shared<const mpc::Plan>(plan));
  ctrl.warmStart(0.0, plan);
  std::mt19937 gen(11);
  std::normal_distribution<double> n01;
  Eigen::VectorXd dx(m.state->ndx()), x(m.state->nx());
  int failed = 0;
  double worst_cost = 0;
  for (int i = 0; i + 3 < m.timeline.size(); i += 3) {
    for (int k = 0; k < dx.size(); ++k) dx[k] = 0.002 * n01(gen);
    m.state->integrate(plan.xs[i], dx, x);
    const mpc::ReplanResult r = ctrl.replan(m.timeline.node(i).t, x, featuresAt(task, m, x.head(m.robot->nq), m.timeline.node(i).t));
    failed += r.status == runtime::SolverStatus::RegularizationLimit || r.status == runtime::SolverStatus::NumericalFailure;
    worst_cost = std::max(worst_cost, r.cost);
  }
  EXPECT_EQ(failed, 0);
  // 325 here (the offline plan's cost over the whole 9 s is 402); a window blown up by a diverged
  // rollout was 1e159.
  EXPECT_LT(worst_cost, 1e3);
  std::printf("[ replan sweep ] %d failed replans, worst window cost %.1f\n", failed, worst_cost);
}

// The offline plan does not turn the gripper on the table (its point contact would let it, and the
// simulator's box gripper then pivots on a corner), and loads the hand gradually.
TEST(RecedingHorizon, ThePlanHoldsTheHandsHeadingOnTheTableAndLoadsItGradually) {
  const Fixture& w = wholeTask();
  const auto& m = *w.models;
  Eigen::VectorXd P(12 * m.robot->nFrames());
  double heading_min = std::numeric_limits<double>::infinity(), heading_max = -heading_min;
  for (int i = 0; i < m.timeline.size(); ++i) {
    if (!m.timeline.node(i).hand_on_table) continue;
    m.robot->frame_placements(w.plan.xs[i].data(), P.data());
    const Eigen::Map<const Eigen::Matrix3d> R(P.data() + 12 * m.hand_frame + 3);
    const double heading = std::atan2(R(1, 0), R(0, 0));
    heading_min = std::min(heading_min, heading);
    heading_max = std::max(heading_max, heading);
  }
  const mpc::PlanMetrics metrics = mpc::evaluatePlan(w.task, m, w.plan);
  std::printf("[ hand on the table ] heading range %.3f rad, force peak %.1f N\n", heading_max - heading_min,
              metrics.hand_force_peak_n);
  // With the paper task's costs: 0.12 rad and 63 N; without hand_angular_velocity and
  // hand_load_ramp: 0.36 rad and 125 N.
  EXPECT_LT(heading_max - heading_min, 0.2);
  EXPECT_LT(metrics.hand_force_peak_n, 100);
}

// The plan touches down with the reaching arm nearly at rest (arm_touchdown_velocity), not with
// the shoulder and the wrist turning about the resting tip.
TEST(RecedingHorizon, ThePlanTouchesDownWithTheArmNearlyAtRest) {
  const Fixture& w = wholeTask();
  const auto& m = *w.models;
  const int i_impact = m.timeline.impactOf(w.task.hand_contact_name);
  ASSERT_GT(i_impact, 0);
  const Eigen::VectorXd& x = w.plan.xs[i_impact];  // the state the impulse acts on
  double fastest = 0;
  for (const std::string& joint : w.task.hand_arm_joints)
    fastest = std::max(fastest, std::abs(x[m.robot->nq + m.robot->nb() + m.robot->jointIndex(joint)]));
  std::printf("[ touch-down ] fastest arm joint %.2f rad/s\n", fastest);
  EXPECT_LT(fastest, 0.6);
}

namespace {

// How far below the table top the nominal of a window planned 0.1 s before the hand's impact takes
// the tip before the impact, from the plan's own state there, tracking the plan as talos_sim does
// (one DDP iteration). The window has no table: only its costs keep the hand out of it.
double tipBelowTheTableBeforeTheImpact(const Fixture& w, double hand_above_table_weight) {
  mpc::Task task = w.task;
  task.weights.hand_above_table = hand_above_table_weight;
  const auto models = std::make_shared<const mpc::TaskModels>(
      mpc::buildTaskModels(task, {.reference = {w.plan.xs, w.plan.us}}));
  const auto& m = *models;
  const double t_impact = m.timeline.node(m.timeline.impactOf(task.hand_contact_name)).t;
  const int i = m.timeline.indexAt(t_impact - 0.1);
  const double t = m.timeline.node(i).t;
  const Eigen::VectorXd& x = w.plan.xs[i];
  mpc::RecedingHorizonController ctrl(task, models, {});
  ctrl.setReference(std::make_shared<const mpc::Plan>(w.plan));
  ctrl.warmStart(t, w.plan);
  ctrl.replan(t, x, featuresAt(task, m, x.head(m.robot->nq), t));
  runtime::io::Policy policy = ctrl.make_policy();
  ctrl.writePolicy(policy);
  Eigen::VectorXd P(12 * m.robot->nFrames());
  double lowest = std::numeric_limits<double>::infinity();
  for (int j = 0; j < policy.n_knots && policy.t[j] < t_impact; ++j) {
    const Eigen::VectorXd q = policy.q.col(j);
    m.robot->frame_placements(q.data(), P.data());
    lowest = std::min(lowest, P[12 * m.hand_frame + 2]);
  }
  return task.table.top_height - lowest;
}

}  // namespace

TEST(RecedingHorizon, AWindowPlannedBeforeTheTouchDownKeepsTheHandAboveTheTable) {
  const Fixture& w = wholeTask();
  const double with = tipBelowTheTableBeforeTheImpact(w, w.task.weights.hand_above_table);
  const double without = tipBelowTheTableBeforeTheImpact(w, 0.0);
  std::printf("[ before the touch-down ] the window's tip goes %.2f mm below the table top, %.2f mm without "
              "hand_above_table\n",
              1e3 * with, 1e3 * without);
  EXPECT_LT(with, 1e-3) << "0.28 mm at the task's weights (1.8 mm without arm_touchdown_velocity, 3.0 mm with "
                           "hand_above_table at 1e7 as well): the barrier is soft";
  EXPECT_GT(without, 2 * with) << "8.8 mm without the barrier";
}

namespace {

// Options that re-solve the reference for targets that moved (delay_s, iterations: of the
// re-solve).
mpc::RecedingHorizonOptions reSolving(double delay_s, int iterations, int coarsening) {
  mpc::RecedingHorizonOptions o;
  o.reference_replan_delay_s = delay_s;
  o.reference_replan_iterations = iterations;
  o.reference_replan_coarsening = coarsening;
  return o;
}

// Replans at the plan's nodes i, i + 1, ... (n at most, or until a re-solve is adopted), the robot
// on the plan and its camera seeing the moved task's targets.
void replanAlongThePlan(mpc::RecedingHorizonController& ctrl, const Fixture& w, const mpc::Task& moved, int i, int n,
                        bool until_adopted = false) {
  const auto& m = *w.models;
  for (int k = 0; k < n && !(until_adopted && ctrl.referenceUpdates() > 0); ++k) {
    const double t = m.timeline.node(i + k).t;
    const Eigen::VectorXd& x = w.plan.xs[i + k];
    ctrl.replan(t, x, featuresAt(moved, m, x.head(m.robot->nq), t));
  }
}

// The largest image error (px) of task's targets seen from plan's final state.
double finalVisualError(const mpc::Task& task, const mpc::TaskModels& m, const mpc::Plan& plan) {
  const auto s = mpc::projectTargets(task, m, plan.xs.back().head(m.robot->nq));
  double worst = 0;
  for (int j = 0; j < 4; ++j) worst = std::max(worst, (s[j] - task.visual.desired_px[j]).norm());
  return worst;
}

}  // namespace

// Targets 10 cm nearer than the plan's: once two frames agree, the visual phase of the reference
// is re-solved for them (the reach before it kept), and reset() goes back to the task's plan.
TEST(RecedingHorizon, ReSolvesTheVisualPhaseForTargetsThatMoved) {
  const Fixture& w = wholeTask();
  const auto& m = *w.models;
  const mpc::Task moved = mpc::withTargetsShifted(w.task, {-0.10, 0, 0});  // 10 cm nearer
  const int i_impact = m.timeline.impactOf(w.task.hand_contact_name);
  ASSERT_GT(i_impact, 0);
  // Adopted at the next replan, which waits for it.
  // On the default coarse nodes.
  mpc::RecedingHorizonController ctrl(w.task, w.models,
                                      reSolving(0.0, 30, mpc::RecedingHorizonOptions{}.reference_replan_coarsening));
  const auto task_plan = std::make_shared<const mpc::Plan>(w.plan);
  ctrl.setReference(task_plan);
  const int i = i_impact - 10;
  ctrl.warmStart(m.timeline.node(i).t, w.plan);
  replanAlongThePlan(ctrl, w, moved, i, 3);
  ASSERT_EQ(ctrl.referenceUpdates(), 1);
  const mpc::Plan& re = *ctrl.reference();
  EXPECT_EQ(re.xs[i_impact], w.plan.xs[i_impact]) << "the reach and its impact are the task plan's";
  // The adoption restarted the window from the re-solve: its last state is the new reference's,
  // not the task plan's, whose camera is far from the moved targets.
  const int T = ctrl.windowNodes(), i_end = ctrl.windowStart() + T;
  ASSERT_GT(i_end, i_impact + 50);
  const Eigen::VectorXd& x_end = ctrl.solver().xs(T);
  const double to_new = (x_end - re.xs[i_end]).norm(), to_old = (x_end - w.plan.xs[i_end]).norm();
  std::printf("[ adoption ] the window's last state is %.4f from the re-solve's, %.4f from the task plan's\n", to_new,
              to_old);
  EXPECT_LT(to_new, 0.2 * to_old);
  const double before = finalVisualError(moved, m, w.plan), after = finalVisualError(moved, m, re);
  std::printf("[ targets 10 cm nearer ] the plan ends %.1f px off them, its re-solve %.2f px (%d iterations)\n", before,
              after, re.result.iterations);
  EXPECT_GT(before, 20.0);
  EXPECT_LT(after, 3.0);
  runtime::io::MeasuredState x0;
  x0.t = 0;
  x0.q = w.plan.xs[0].head(m.robot->nq);
  x0.v = w.plan.xs[0].tail(m.robot->nv);
  ctrl.reset(x0);
  EXPECT_EQ(ctrl.reference(), task_plan);
  EXPECT_EQ(ctrl.referenceUpdates(), 0);
}

// Until a re-solve for targets seen beyond its threshold is adopted, the window servoes the
// targets its reference was solved for; an estimate within the threshold it follows.
TEST(RecedingHorizon, TheWindowKeepsItsReferencesTargetsUntilAReSolveForMovedOnesIsAdopted) {
  const Fixture& w = wholeTask();
  const auto& m = *w.models;
  const int i = m.timeline.impactOf(w.task.hand_contact_name) - 10;
  ASSERT_GT(i, 0);
  const auto offsetAfterThreeFrames = [&](const Eigen::Vector3d& shift) {
    const mpc::Task moved = mpc::withTargetsShifted(w.task, shift);
    mpc::RecedingHorizonController ctrl(w.task, w.models, reSolving(100.0, 1, 4));  // adopted long after
    ctrl.setReference(std::make_shared<const mpc::Plan>(w.plan));
    ctrl.warmStart(m.timeline.node(i).t, w.plan);
    replanAlongThePlan(ctrl, w, moved, i, 3);
    EXPECT_EQ(ctrl.referenceUpdates(), 0);
    EXPECT_GT(ctrl.targetShift().norm(), 0.5 * shift.norm()) << "the estimate follows the features";
    double worst = 0;
    for (int p = 0; p < 4; ++p) worst = std::max(worst, (ctrl.targetPoints().col(p) - w.task.visual.points_W[p]).norm());
    return worst;
  };
  const double far = offsetAfterThreeFrames({0, -0.10, 0}), near = offsetAfterThreeFrames({0.01, 0, 0});
  std::printf("[ window targets ] %.1e m off the reference's for targets 10 cm away, %.4f m for 1 cm\n", far, near);
  EXPECT_LT(far, 1e-12);
  EXPECT_GT(near, 0.005);
  EXPECT_LT(near, 0.0101);
}

TEST(RecedingHorizon, ReSolvesFromTheNodeWhereTheResultIsAdopted) {
  // Until the adoption the robot tracks the old reference, so the re-solve starts where the old
  // reference will be then, not where it was at the request.
  const Fixture& w = wholeTask();
  const auto& m = *w.models;
  const mpc::Task moved = mpc::withTargetsShifted(w.task, {-0.10, 0, 0});  // 10 cm nearer
  const int i_impact = m.timeline.impactOf(w.task.hand_contact_name);
  // 3 iterations: the start node is the point here, not the solution.
  mpc::RecedingHorizonController ctrl(w.task, w.models, reSolving(0.3, 3, 1));  // on the task's nodes
  ctrl.setReference(std::make_shared<const mpc::Plan>(w.plan));
  const int i = i_impact + 20;  // in the visual phase, the targets in view
  ctrl.warmStart(m.timeline.node(i).t, w.plan);
  replanAlongThePlan(ctrl, w, moved, i, 40, true);
  ASSERT_EQ(ctrl.referenceUpdates(), 1);
  const mpc::Plan& re = *ctrl.reference();
  int first_changed = 0;
  while (re.xs[first_changed] == w.plan.xs[first_changed]) ++first_changed;
  const int i_from = first_changed - 1;  // its start state is the old plan's
  std::printf("[ re-solve ] replans from node %d on; the re-solve started at node %d\n", i, i_from);
  // 0.3 s after the request, which came at the first or second replan (the fit settles in two).
  EXPECT_GE(i_from, i + 30);
  EXPECT_LE(i_from, i + 32);
}

// The same re-solve on nodes 40 ms apart (a quarter of the nodes), resampled onto the task's.
TEST(RecedingHorizon, ACoarseReSolveReachesTheMovedTargetsOnTheTasksNodes) {
  const Fixture& w = wholeTask();
  const auto& m = *w.models;
  const Eigen::Vector3d shift(-0.10, 0, 0);  // 10 cm nearer
  const mpc::Task moved = mpc::withTargetsShifted(w.task, shift);
  const int i_from = m.timeline.impactOf(w.task.hand_contact_name) + 21;  // 5.2 s, not on a 40 ms node
  const double t_from = m.timeline.node(i_from).t;
  const mpc::PlanOptions options{.threads = 2, .max_iter = 30};
  const mpc::ReSolve re = mpc::resolveForTargets(moved, w.models->robot, w.plan, shift, i_from, t_from, options,
                                                 {.coarsening = 4});
  const mpc::Plan& p = re.plan;
  ASSERT_EQ(p.xs.size(), w.plan.xs.size());
  ASSERT_EQ(p.us.size(), w.plan.us.size());
  int first_changed = 0;
  while (p.xs[first_changed] == w.plan.xs[first_changed]) ++first_changed;
  EXPECT_GT(first_changed, i_from) << "the nodes before the re-solve's start are the plan's";
  EXPECT_LE(first_changed, i_from + 4) << "it starts at the first 40 ms node from t_from";
  const double before = finalVisualError(moved, m, w.plan), after = finalVisualError(moved, m, p);
  std::printf("[ coarse re-solve ] %d iterations, %s: the plan ends %.1f px off the moved targets, the re-solve "
              "%.2f px; its largest gap on the task's nodes %.3g\n",
              p.result.iterations, runtime::toString(p.result.status), before, after, p.result.gap);
  EXPECT_GT(before, 20.0);
  EXPECT_LT(after, 3.0);
  // Between coarse nodes the states are interpolated and the controls held: the gaps are the
  // difference between one 40 ms step and four 10 ms ones, not a broken trajectory.
  EXPECT_GT(p.result.gap, 0.0);
  EXPECT_LT(p.result.gap, 0.5);
  EXPECT_EQ(re.models.running.size(), m.running.size()) << "the returned models are on the task's nodes";

  EXPECT_THROW(mpc::resolveForTargets(moved, w.models->robot, w.plan, shift, i_from, t_from, options, {.coarsening = 3}),
               std::invalid_argument)
      << "the step phase (0.8 s) does not last a multiple of 30 ms";
}

// The whole task solved on 40 ms nodes first, then on 20 ms nodes, then on the task's: the same
// optimum in fewer iterations on the task's nodes.
TEST(RecedingHorizon, ACoarseFirstSolveEndsAtTheDirectSolvesOptimum) {
  const Fixture& w = wholeTask();
  // Models of its own: the controllers of the other tests move the fixture's visual targets.
  const mpc::TaskModels models = mpc::buildTaskModels(w.task);
  ASSERT_TRUE(w.plan.coarse_levels.empty()) << "coarsening 1 is the direct solve";
  const mpc::Plan p = mpc::solveCoarseToFine(w.task, models, {}, 4);
  ASSERT_EQ(p.result.status, runtime::SolverStatus::Converged) << runtime::toString(p.result.status);
  ASSERT_EQ(p.coarse_levels.size(), 2u);
  EXPECT_NEAR(p.coarse_levels[0].dt, 0.04, 1e-12);
  EXPECT_NEAR(p.coarse_levels[1].dt, 0.02, 1e-12);
  std::printf("[ coarse first ] %d iterations on 40 ms nodes, %d on 20 ms nodes, then %d on the task's (the direct "
              "solve: %d); cost %.4f (direct %.4f)\n",
              p.coarse_levels[0].iterations, p.coarse_levels[1].iterations, p.result.iterations,
              w.plan.result.iterations, p.result.cost, w.plan.result.cost);
  EXPECT_LT(p.result.gap, 1e-6);
  EXPECT_NEAR(p.result.cost, w.plan.result.cost, 1e-3 * w.plan.result.cost);
  EXPECT_LT(p.result.iterations, w.plan.result.iterations / 2) << "the fine stage starts near the optimum";
  const mpc::PlanMetrics direct = mpc::evaluatePlan(w.task, models, w.plan);
  const mpc::PlanMetrics coarse_first = mpc::evaluatePlan(w.task, models, p);
  EXPECT_NEAR(coarse_first.visual_error_px_final_max, direct.visual_error_px_final_max, 0.1);
  EXPECT_NEAR(coarse_first.hand_position_error_m, direct.hand_position_error_m, 1e-3);
}
