// The receding-horizon controller on the paper task's first three phases (CoM shift, left step
// with its impact, double support). It tracks their offline plan: the loop replays the plan on
// the task's own contact dynamics from a perturbed start with velocity pushes, replanning every
// 30 ms (1 s window, one DDP iteration) and applying u = u* + K (x (-) x*) between replans; the
// closed loop must stay near the plan, and much nearer than the plan's torques replayed open loop
// under the same perturbations (the test is not vacuous). Also: the policy's layout, the line
// search's cap, the deadline, latency compensation, an early touch-down, a corrupt measurement,
// and features back-projected from the camera pose at their exposure.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "receding_horizon_fixtures.hpp"

using namespace rh_test;

namespace {

struct Rollout {
  double com_err_max = 0;   // max over nodes of |com - com_plan|
  double state_err_final = 0;
  bool finite = true;
};

// Runs the timeline on the models' own dynamics from the perturbed start, with pushes at 0.6 s and
// 2.4 s; closed_loop: MPC every 3 nodes, else the plan's torques.
Rollout run(bool closed_loop) {
  const Fixture& f = firstPhases();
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

}  // namespace

TEST(RecedingHorizon, OfflinePlanOfTheFirstPhasesIsFeasible) {
  const Fixture& f = firstPhases();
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
  const Fixture& f = firstPhases();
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
  const Fixture& f = firstPhases();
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

// RecedingHorizonOptions::deadline_s ends a replan's iterations: with 1 ms, less than one
// iteration of the 1 s window takes anywhere, the solve stops at its first check and hands back
// the warm start; without a deadline the same replan runs on to max_iter or convergence.
TEST(RecedingHorizon, AReplanStopsAtItsDeadline) {
  const Fixture& f = firstPhases();
  const auto& m = *f.models;
  auto replan = [&](double deadline_s) {
    mpc::RecedingHorizonOptions o;
    o.max_iter = 20;
    o.deadline_s = deadline_s;
    mpc::RecedingHorizonController ctrl(f.task, f.models, o);
    ctrl.warmStart(1.5, f.plan);
    std::mt19937 gen(4);
    std::normal_distribution<double> n01;
    Eigen::VectorXd dx(m.state->ndx()), x(m.state->nx());
    for (int i = 0; i < dx.size(); ++i) dx[i] = 0.01 * n01(gen);
    const double t = 1.53;
    m.state->integrate(f.plan.xs[m.timeline.indexAt(t)], dx, x);
    return ctrl.replan(t, x, featuresAt(f.task, m, x.head(m.robot->nq), t));
  };
  const mpc::ReplanResult bounded = replan(1e-3), free = replan(0.0);
  std::printf("[ deadline ] 1 ms: %d iterations; none: %d iterations\n", bounded.iterations, free.iterations);
  EXPECT_EQ(bounded.status, runtime::SolverStatus::DeadlineReached);
  EXPECT_EQ(bounded.iterations, 0);
  EXPECT_NE(free.status, runtime::SolverStatus::DeadlineReached);
  EXPECT_GT(free.iterations, 1);
}

// Latency compensation: the io replan plans from the measured state carried forward by the
// previous replan's compute time, so the policy's first knot is the measured state moved along
// its velocity (without it, the measured state itself).
TEST(RecedingHorizon, LatencyCompensationPlansFromThePredictedState) {
  const Fixture& f = firstPhases();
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
  const Fixture& f = firstPhases();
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
  const Fixture& f = firstPhases();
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
