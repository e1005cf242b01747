// The receding-horizon controller tracks an offline plan: the plan of the paper's first three
// phases (CoM shift, left step with its impact, double support) is solved offline; the loop then
// replays it on the task's own contact dynamics from a perturbed start with velocity pushes,
// replanning every 30 ms (1 s window, one DDP iteration) and applying u = u* + K (x (-) x*)
// between replans. The closed loop must stay near the plan, and much nearer than the plan's
// torques replayed open loop under the same perturbations (the test is not vacuous).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "mpc/offline_plan.hpp"
#include "mpc/plan_metrics.hpp"
#include "mpc/receding_horizon.hpp"
#include "mpc/task_models.hpp"

namespace {

struct Fixture {
  mpc::Task task;
  std::shared_ptr<const mpc::TaskModels> models;
  mpc::Plan plan;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture f;
    f.task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
    f.task.phases.resize(3);  // up to the double support after the step: 3 s
    f.models = std::make_shared<const mpc::TaskModels>(mpc::buildTaskModels(f.task));
    mpc::PlanOptions po;
    po.max_iter = 100;
    f.plan = mpc::solveOffline(*f.models, po);
    return f;
  }();
  return f;
}

// The task's points as the camera sees them at configuration q, in a frame exposed at time stamp.
runtime::io::ImageFeatures featuresAt(const mpc::Task& task, const mpc::TaskModels& m, const Eigen::VectorXd& q,
                                      double stamp) {
  runtime::io::ImageFeatures f;
  f.stamp = stamp;
  const auto s = mpc::projectTargets(task, m, q);
  f.n_points = 4;
  for (int i = 0; i < 4; ++i) {
    f.points[i].u = s[i].x();
    f.points[i].v = s[i].y();
    f.points[i].seen = std::isfinite(s[i].x());
  }
  return f;
}

Eigen::Vector3d comOf(const mpc::TaskModels& m, const Eigen::VectorXd& x) {
  Eigen::Vector3d c;
  Eigen::MatrixXd J(3, m.robot->nv);
  m.robot->center_of_mass(x.data(), c.data(), J.data());
  return c;
}

struct Rollout {
  double com_err_max = 0;   // max over nodes of |com - com_plan|
  double state_err_final = 0;
  bool finite = true;
};

// Runs the timeline on the models' own dynamics from the perturbed start, with pushes at 0.6 s and
// 2.4 s; closed_loop: MPC every 3 nodes, else the plan's torques.
Rollout run(bool closed_loop) {
  const Fixture& f = fixture();
  const mpc::TaskModels& m = *f.models;
  const auto& st = *m.state;
  const int N = m.timeline.size(), nv = m.robot->nv;
  std::mt19937 gen(3);
  std::normal_distribution<double> n01;
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(st.ndx());
  for (int k = 0; k < nv; ++k) dx[k] = 0.005 * n01(gen);  // ~5 mm / 5 mrad on every coordinate
  Eigen::VectorXd x(st.nx());
  st.integrate(f.plan.xs[0], dx, x);

  mpc::RecedingHorizonOptions o;
  o.horizon_s = 1.0;
  o.max_iter = 1;
  o.target_gain = 0.0;
  mpc::RecedingHorizonController ctrl(f.task, f.models, o);
  ctrl.warmStart(0.0, f.plan);
  runtime::io::Policy policy = ctrl.make_policy();

  std::vector<std::unique_ptr<runtime::ActionData>> data;
  for (int i = 0; i < N; ++i) data.push_back(m.running[i]->createData(m.nuMax()));
  Rollout r;
  Eigen::VectorXd u(m.nuMax()), e(st.ndx()), xs_star(st.nx());
  int knot = 0;
  for (int i = 0; i < N; ++i) {
    const auto& node = m.timeline.node(i);
    const runtime::ActionModel& model = *m.running[i];
    if (closed_loop && !node.impulse && i % 3 == 0) {
      const mpc::ReplanResult rr = ctrl.replan(node.t, x, featuresAt(f.task, m, x.head(m.robot->nq), node.t));
      EXPECT_NE(rr.status, runtime::SolverStatus::NumericalFailure) << "t = " << node.t;
      ctrl.writePolicy(policy);
      knot = 0;
    }
    if (node.t >= 0.6 - 1e-9 && node.t < 0.61 - 1e-9) x.segment(m.robot->nq, 3) += Eigen::Vector3d(0.05, -0.05, 0);
    if (node.t >= 2.4 - 1e-9 && node.t < 2.41 - 1e-9) x.segment(m.robot->nq, 3) += Eigen::Vector3d(-0.05, 0.05, 0);
    if (node.impulse) {
      model.calc(*data[i], x, Eigen::VectorXd());
    } else {
      if (closed_loop) {
        while (knot + 1 < policy.n_knots && policy.t[knot] < node.t - 1e-9) ++knot;
        xs_star.head(m.robot->nq) = policy.q.col(knot);
        xs_star.tail(nv) = policy.v.col(knot);
        st.difference(xs_star, x, e);
        u = policy.u.col(knot) + policy.K[knot] * e;
      } else {
        u = f.plan.us[i];
      }
      model.calc(*data[i], x, u);
    }
    x = data[i]->xnext;
    if (!x.allFinite()) {
      r.finite = false;
      return r;
    }
    r.com_err_max = std::max(r.com_err_max, (comOf(m, x) - comOf(m, f.plan.xs[i + 1])).norm());
  }
  st.difference(f.plan.xs[N], x, e);
  r.state_err_final = e.norm();
  return r;
}

// The offline plan of the whole paper task, shared by the tests that need it (about 30 s to solve).
const Fixture& wholeTask() {
  static const Fixture w = [] {
    Fixture w;
    w.task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
    w.models = std::make_shared<const mpc::TaskModels>(mpc::buildTaskModels(w.task));
    w.plan = mpc::solveCoarseToFine(w.task, *w.models, {}, 1);  // the direct solve, as the simulator's
    return w;
  }();
  return w;
}

}  // namespace

TEST(RecedingHorizon, OfflinePlanOfTheFirstPhasesIsFeasible) {
  const Fixture& f = fixture();
  EXPECT_LT(f.plan.result.gap, 1e-6) << runtime::toString(f.plan.result.status);
  const mpc::PlanMetrics pm = mpc::evaluatePlan(f.task, *f.models, f.plan);
  EXPECT_LT(pm.com_tracking_error_rms_m, 0.02);
  EXPECT_LT(pm.foot_landing_error_m, 0.02);
}

TEST(RecedingHorizon, TracksThePlanUnderPerturbations) {
  const Rollout closed = run(true), open = run(false);
  ASSERT_TRUE(closed.finite);
  std::printf("CoM deviation from the plan: closed loop max %.4f m (final state error %.4f), open loop max %.3g m "
              "(final %.3g)%s\n",
              closed.com_err_max, closed.state_err_final, open.com_err_max, open.state_err_final,
              open.finite ? "" : " (open loop diverged)");
  EXPECT_LT(closed.com_err_max, 0.02);
  EXPECT_LT(closed.state_err_final, 0.5);
  if (open.finite) {
    EXPECT_GT(open.com_err_max, 3 * closed.com_err_max);
  }
}

// The policy handed out: knot times increase by dt (impacts skipped), the first knot is at the
// replan's node and the gains have the policy's dimensions.
TEST(RecedingHorizon, PolicyLayout) {
  const Fixture& f = fixture();
  mpc::RecedingHorizonOptions o;
  mpc::RecedingHorizonController ctrl(f.task, f.models, o);
  ctrl.warmStart(1.5, f.plan);
  const auto x = f.plan.xs[f.models->timeline.indexAt(1.6)];
  const mpc::ReplanResult rr = ctrl.replan(1.6, x, featuresAt(f.task, *f.models, x.head(39), 1.6));
  EXPECT_EQ(rr.node, f.models->timeline.indexAt(1.6));
  EXPECT_EQ(rr.window, 102);
  runtime::io::Policy p = ctrl.make_policy();
  ctrl.writePolicy(p);
  EXPECT_EQ(p.n_knots, 101);  // the window holds the landing impulse at 2.0 s
  EXPECT_NEAR(p.t[0], 1.6, 1e-9);
  for (int j = 1; j < p.n_knots; ++j) EXPECT_NEAR(p.t[j] - p.t[j - 1], 0.01, 1e-9);
  EXPECT_EQ(p.K[0].rows(), 32);
  EXPECT_EQ(p.K[0].cols(), 76);
  EXPECT_GT(p.K[0].norm(), 0.0);
}

// RecedingHorizonOptions::line_search_steps caps a replan's line search: with two step lengths
// it tries 1 and 1/2 at most. Perturbed states make it reject steps, so the cap is reached.
TEST(RecedingHorizon, ReplanLineSearchTriesAtMostTheConfiguredSteps) {
  const Fixture& f = fixture();
  const auto& m = *f.models;
  mpc::RecedingHorizonOptions o;
  o.line_search_steps = 2;
  mpc::RecedingHorizonController ctrl(f.task, f.models, o);
  ctrl.warmStart(1.5, f.plan);
  std::mt19937 gen(3);
  std::normal_distribution<double> n01;
  Eigen::VectorXd dx(m.state->ndx()), x(m.state->nx());
  int capped = 0;
  for (int k = 0; k < 10; ++k) {
    const double t = 1.53 + 0.03 * k;
    for (int i = 0; i < dx.size(); ++i) dx[i] = 0.02 * n01(gen);
    m.state->integrate(f.plan.xs[m.timeline.indexAt(t)], dx, x);
    const mpc::ReplanResult r = ctrl.replan(t, x, featuresAt(f.task, m, x.head(m.robot->nq), t));
    ASSERT_GE(r.line_search_trials, 1) << t;
    ASSERT_LE(r.line_search_trials, 2) << t;
    EXPECT_TRUE(r.step == 0.0 || r.step == 0.5 || r.step == 1.0) << t << ": step " << r.step;
    EXPECT_EQ(ctrl.last_report().line_search_trials, r.line_search_trials) << t;
    EXPECT_EQ(ctrl.last_report().step, r.step) << t;
    capped += r.line_search_trials == 2;
  }
  std::printf("[ figures ] %d of 10 perturbed replans reached the cap of 2 step lengths\n", capped);
  EXPECT_GT(capped, 0);
}

// Latency compensation: the io replan plans from the measured state carried forward by the
// previous replan's compute time, so the policy's first knot is the measured state moved along
// its velocity (without it, the measured state itself).
TEST(RecedingHorizon, LatencyCompensationPlansFromThePredictedState) {
  const Fixture& f = fixture();
  const auto& m = *f.models;
  runtime::io::Policy policy[2];
  for (const bool compensate : {false, true}) {
    mpc::RecedingHorizonOptions o;
    o.latency_compensation = compensate;
    mpc::RecedingHorizonController ctrl(f.task, f.models, o);
    ctrl.warmStart(0.6, f.plan);
    runtime::io::MeasuredState x(m.robot->nq, m.robot->nv, m.robot->nu);
    for (const double t : {0.6, 0.63}) {  // the second replan knows the first one's compute time
      const Eigen::VectorXd& xp = f.plan.xs[m.timeline.indexAt(t)];
      x.t = t;
      x.q = xp.head(m.robot->nq);
      x.v = xp.tail(m.robot->nv);
      policy[compensate] = ctrl.make_policy();
      ASSERT_NE(ctrl.replan(x, featuresAt(f.task, m, x.q, x.t), policy[compensate]), runtime::io::ReplanStatus::kFailed);
    }
    Eigen::VectorXd x_meas(m.state->nx()), x_knot(m.state->nx()), dx(m.state->ndx());
    x_meas << x.q, x.v;
    x_knot << policy[compensate].q.col(0), policy[compensate].v.col(0);
    m.state->difference(x_meas, x_knot, dx);
    const Eigen::VectorXd dq = dx.head(m.robot->nv);
    if (!compensate) {
      EXPECT_LT(dq.norm(), 1e-12);
    } else {
      // dq = delay v (+ the nominal acceleration's part): along v, for a delay of a replan's time
      const double delay = dq.dot(x.v) / x.v.squaredNorm();
      std::printf("[ figures ] compensated delay %.1f ms, |v| %.3f\n", 1e3 * delay, x.v.norm());
      EXPECT_GT(delay, 1e-4);
      EXPECT_LT(delay, 0.5);
      EXPECT_LT((dq - delay * x.v).norm(), 0.1 * dq.norm());
    }
  }
}

// Replans 10 ms apart with a 30 ms compensated delay: each window starts at the last
// prediction, so an acceleration read from the window's states fed the prediction's error back
// and the predicted velocity grew without bound (5e9 rad/s at a 15 ms delay; talos_sim at a
// 60 Hz camera fell at 0.5 s).
TEST(RecedingHorizon, LatencyCompensationStaysBoundedWhenReplansComeFasterThanTheDelay) {
  const Fixture& f = fixture();
  const auto& m = *f.models;
  mpc::RecedingHorizonOptions o;
  o.latency_compensation = true;
  o.compensated_delay_s = 0.03;
  mpc::RecedingHorizonController ctrl(f.task, f.models, o);
  ctrl.setReference(std::make_shared<const mpc::Plan>(f.plan));
  ctrl.warmStart(0.3, f.plan);
  runtime::io::MeasuredState x(m.robot->nq, m.robot->nv, m.robot->nu);
  runtime::io::Policy policy = ctrl.make_policy();
  const int nv = m.robot->nv;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  double dv_max = 0;
  for (int i = 0; i < 60; ++i) {
    const double t = 0.3 + 0.01 * i;
    const Eigen::VectorXd& xp = f.plan.xs[m.timeline.indexAt(t)];
    x.t = t;
    x.q = xp.head(m.robot->nq);
    x.v = xp.tail(m.robot->nv);
    for (int j = 0; j < m.robot->nv; ++j) x.v[j] += noise(rng);  // measurement noise, rad/s
    ASSERT_NE(ctrl.replan(x, featuresAt(f.task, m, x.q, x.t), policy), runtime::io::ReplanStatus::kFailed) << "t " << t;
    // The window starts at the measured state carried forward by the delay: v by the reference
    // plan's acceleration over it, q by the mean velocity.
    const int k = m.timeline.indexAt(t - 0.5 * f.task.dt);
    const Eigen::VectorXd dv = (0.03 / f.task.dt) * (f.plan.xs[k + 1].tail(nv) - f.plan.xs[k].tail(nv));
    Eigen::VectorXd dx(2 * nv), x_meas(m.state->nx()), x_expected(m.state->nx());
    dx << 0.03 * x.v + 0.015 * dv, dv;
    x_meas << x.q, x.v;
    m.state->integrate(x_meas, dx, x_expected);
    ASSERT_LT((ctrl.solver().problem().x0() - x_expected).cwiseAbs().maxCoeff(), 1e-12) << "t " << t;
    // The policy's first knot, after a step that need not close the first gap, stays near it.
    dv_max = std::max(dv_max, (policy.v.col(0) - x.v).cwiseAbs().maxCoeff());
  }
  std::printf("[ figures ] max |v_knot0 - v_measured| over 60 replans: %.3f rad/s\n", dv_max);
  EXPECT_LT(dv_max, 0.05);  // 0.008 measured; a feedback of the prediction's error grew to 5e9
}

// An early touch-down: the measured hand is at the table's height (here the table top is put
// at the hand's height at the start) in the last 0.3 s before the planned impact; the timeline
// then runs from the impact on, the policy's knots keep the clock's times, and with a reference
// plan the window restarts from it.
TEST(RecedingHorizon, TheTimelineFollowsAnEarlyTouchDown) {
  const mpc::Task task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
  const auto models = std::make_shared<const mpc::TaskModels>(mpc::buildTaskModels(task));
  const auto& tl = models->timeline;
  const int impact = tl.impactOf(task.hand_contact_name);
  ASSERT_GE(impact, 0);
  const double t_impact = tl.node(impact).t;
  Eigen::VectorXd P(12 * models->robot->nFrames());
  models->robot->frame_placements(models->x0.data(), P.data());
  mpc::Task touching = task;
  touching.table.top_height = P[12 * models->hand_frame + 2] - 0.0003;  // within touch_tolerance_m
  const auto features = featuresAt(task, *models, models->x0.head(models->robot->nq), 0.0);  // x0 throughout

  mpc::RecedingHorizonController above(task, models, {}), on(touching, models, {});
  above.replan(t_impact - 0.2, models->x0, features);
  EXPECT_EQ(above.timeShift(), 0.0) << "the hand is 10 cm above the table";
  on.replan(t_impact - 0.4, models->x0, features);
  EXPECT_EQ(on.timeShift(), 0.0) << "too early for a touch-down";
  const mpc::ReplanResult r = on.replan(t_impact - 0.2, models->x0, features);
  EXPECT_NEAR(on.timeShift(), 0.2, 1e-12);
  EXPECT_EQ(r.node, impact);
  runtime::io::Policy p = on.make_policy();
  on.writePolicy(p);
  EXPECT_NEAR(p.t[0], t_impact - 0.2, 1e-9);

  // With a reference plan the jump restarts the window from it; the next replan shifts again.
  mpc::Plan reference;
  reference.xs.assign(tl.size() + 1, models->x0);
  reference.us = models->u_guess;
  mpc::RecedingHorizonController tracking(touching, models, {});
  tracking.setReference(std::make_shared<const mpc::Plan>(reference));
  EXPECT_TRUE(tracking.replan(t_impact - 0.4, models->x0, features).reseeded) << "the first replan";
  EXPECT_FALSE(tracking.replan(t_impact - 0.37, models->x0, features).reseeded) << "too early for a touch-down";
  EXPECT_TRUE(tracking.replan(t_impact - 0.2, models->x0, features).reseeded) << "the touch-down";
  EXPECT_NEAR(tracking.timeShift(), 0.2, 1e-12);
  EXPECT_FALSE(tracking.replan(t_impact - 0.17, models->x0, features).reseeded);
}

TEST(RecedingHorizon, ACorruptMeasurementIsRejectedAndTheWindowKept) {
  const Fixture& f = fixture();
  const auto& m = *f.models;
  mpc::RecedingHorizonController ctrl(f.task, f.models, {});
  ctrl.setReference(std::make_shared<const mpc::Plan>(f.plan));
  ctrl.warmStart(1.5, f.plan);
  const int i = m.timeline.indexAt(1.6);
  Eigen::VectorXd x = f.plan.xs[i];
  x.tail(m.robot->nv).setConstant(std::numeric_limits<double>::quiet_NaN());
  const auto features = featuresAt(f.task, m, f.plan.xs[i].head(m.robot->nq), 1.6);
  // The window as the warm start left it, to the bit.
  std::vector<Eigen::VectorXd> xs_before, us_before;
  for (int k = 0; k <= ctrl.windowNodes(); ++k) xs_before.push_back(ctrl.solver().xs(k));
  for (int k = 0; k < ctrl.windowNodes(); ++k) us_before.push_back(ctrl.solver().us(k));
  EXPECT_EQ(ctrl.replan(1.6, x, features).status, runtime::SolverStatus::InvalidArgument);
  runtime::io::MeasuredState measured(m.robot->nq, m.robot->nv, m.robot->nu);
  measured.t = 1.6;
  measured.q = x.head(m.robot->nq);
  measured.v = x.tail(m.robot->nv);
  runtime::io::Policy policy = ctrl.make_policy();
  policy.n_knots = 7;  // a marker: a failed replan leaves the caller's policy alone
  policy.u.setConstant(3.0);
  EXPECT_EQ(ctrl.replan(measured, features, policy), runtime::io::ReplanStatus::kFailed);
  EXPECT_EQ(policy.n_knots, 7);
  EXPECT_EQ(policy.u.minCoeff(), 3.0);
  EXPECT_EQ(policy.u.maxCoeff(), 3.0);
  for (int k = 0; k <= ctrl.windowNodes(); ++k) ASSERT_EQ(ctrl.solver().xs(k), xs_before[size_t(k)]) << "node " << k;
  for (int k = 0; k < ctrl.windowNodes(); ++k) ASSERT_EQ(ctrl.solver().us(k), us_before[size_t(k)]) << "node " << k;

  const int j = m.timeline.indexAt(1.63);
  const mpc::ReplanResult good = ctrl.replan(1.63, f.plan.xs[j], features);
  EXPECT_EQ(good.status, runtime::SolverStatus::MaxIterations);
  EXPECT_FALSE(good.reseeded) << "the kept window, shifted, is the warm start";
  Eigen::VectorXd dx(m.state->ndx());
  for (int k = 0; k <= ctrl.windowNodes(); k += 20) {
    m.state->difference(f.plan.xs[std::min(j + k, m.timeline.size())], ctrl.solver().xs(k), dx);
    EXPECT_LT(dx.norm(), 0.5) << "window node " << k;  // and finite
  }
}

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
  // With the paper task's costs: 0.12 rad and 65 N; without hand_angular_velocity and
  // hand_load_ramp: 0.36 rad and 125 N.
  EXPECT_LT(heading_max - heading_min, 0.2);
  EXPECT_LT(metrics.hand_force_peak_n, 100);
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
  EXPECT_LT(with, 4e-3) << "3.0 mm at the task's weight (1e7): the barrier is soft (1.8 mm at 1e8)";
  EXPECT_GT(without, 2 * with) << "9.0 mm without the barrier";
}

// A frame delivered one frame late (the robot 5 cm further on) is back-projected from the camera
// pose at its exposure: the target estimate stays on the points. Read as if it were fresh, it
// moves them by centimetres.
TEST(RecedingHorizon, FeaturesAreBackProjectedFromTheCameraPoseAtTheirExposure) {
  const mpc::Task task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
  const auto models = std::make_shared<const mpc::TaskModels>(mpc::buildTaskModels(task));
  const auto& m = *models;
  const Eigen::VectorXd x1 = m.x0;
  Eigen::VectorXd x2 = x1;
  x2[0] += 0.05;
  const double t1 = 1.0, t2 = t1 + 1.0 / 30.0;
  auto target_error = [&](double stamp_of_late_frame) {
    mpc::RecedingHorizonOptions o;
    o.target_gain = 1.0;
    mpc::RecedingHorizonController ctrl(task, models, o);
    ctrl.start(t1, x1);
    ctrl.replan(t1, x1, featuresAt(task, m, x1.head(m.robot->nq), t1));
    ctrl.replan(t2, x2, featuresAt(task, m, x1.head(m.robot->nq), stamp_of_late_frame));
    double worst = 0;
    for (int i = 0; i < 4; ++i) worst = std::max(worst, (ctrl.targetPoints().col(i) - task.visual.points_W[i]).norm());
    return worst;
  };
  const double at_exposure = target_error(t1), as_if_fresh = target_error(t2);
  std::printf("[ late frame ] target error %.2e m from the exposure's pose, %.3f m from the newest\n", at_exposure,
              as_if_fresh);
  EXPECT_LT(at_exposure, 1e-6);
  EXPECT_GT(as_if_fresh, 0.02);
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
  const mpc::Task moved = mpc::withTargetsShifted(w.task, {-0.10, 0, 0});  // 10 cm nearer
  const int i_from = m.timeline.impactOf(w.task.hand_contact_name) + 21;   // 5.2 s, not on a 40 ms node
  const double t_from = m.timeline.node(i_from).t;
  const mpc::PlanOptions options{.threads = 2, .max_iter = 30};
  const mpc::ReSolve re = mpc::resolveForTargets(moved, w.models->robot, w.plan, i_from, t_from, options,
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

  EXPECT_THROW(mpc::resolveForTargets(moved, w.models->robot, w.plan, i_from, t_from, options, {.coarsening = 3}),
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
