// Zero heap allocation in the receding-horizon step: 1,000 replans of the paper's task (1 s
// window, two threads, box-FDDP, one iteration each) after a warm-up, counted by the shared
// malloc / operator new hook (tests/support/alloc_counter). The replan times sweep the whole
// timeline (every contact phase, both impacts, the hand contact, the visual phase with target
// updates from features) and wrap around, which also exercises the restart path. The second test
// runs the controller as talos_sim does, tracking a reference plan.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "alloc_counter.hpp"
#include "mpc/planned_controller.hpp"
#include "mpc/receding_horizon.hpp"
#include "receding_horizon_fixtures.hpp"

TEST(ReplanAlloc, ThousandReplansAllocateNothing) {
  const mpc::Task task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
  mpc::RecedingHorizonOptions o;
  o.horizon_s = 1.0;
  o.threads = 2;
  o.max_iter = 1;
  o.reset_iter = 3;
  o.latency_compensation = true;  // its state prediction is in the loop too
  mpc::RecedingHorizonController ctrl(task, o);
  const auto& m = ctrl.models();
  std::mt19937 gen(5);
  std::normal_distribution<double> n01;
  std::vector<Eigen::VectorXd> xs(32, m.x0);
  std::vector<runtime::io::ImageFeatures> fs(32);
  for (int i = 0; i < 32; ++i) {
    Eigen::VectorXd dx(m.state->ndx());
    for (int k = 0; k < dx.size(); ++k) dx[k] = 0.01 * n01(gen);
    m.state->integrate(m.x0, dx, xs[i]);
    fs[i].n_points = 4;
    for (int p = 0; p < 4; ++p) {
      fs[i].points[p].u = task.visual.desired_px[p].x() + 20 * n01(gen);
      fs[i].points[p].v = task.visual.desired_px[p].y() + 20 * n01(gen);
      fs[i].points[p].seen = p != i % 5;
    }
  }
  runtime::io::Policy policy = ctrl.make_policy();
  const double period = 0.03;  // camera rate
  const int per_sweep = static_cast<int>(task.duration() / period);
  ctrl.start(0.0, xs[0]);
  // Every other replan through the io::Controller interface (the simulator's and the bridge's):
  // latency compensation's state prediction, the solve, the policy's write-out.
  runtime::io::MeasuredState x(m.robot->nq, m.robot->nv, m.robot->nu);
  int failures = 0, targets = 0;
  auto replan = [&](int i) {
    const double t = (i % per_sweep) * period;
    fs[i % 32].stamp = t;
    if (i % 2 == 0) {
      x.t = t;
      x.q = xs[i % 32].head(m.robot->nq);
      x.v = xs[i % 32].tail(m.robot->nv);
      failures += ctrl.replan(x, fs[i % 32], policy) == runtime::io::ReplanStatus::kFailed;
      return;
    }
    const mpc::ReplanResult r = ctrl.replan(t, xs[i % 32], fs[i % 32]);
    ctrl.writePolicy(policy);
    failures += r.status == runtime::SolverStatus::NumericalFailure || r.status == runtime::SolverStatus::RegularizationLimit;
    targets += r.points_used > 0;
  };
  for (int i = 0; i < 20; ++i) replan(i);  // warm-up
  failures = targets = 0;
  const std::uint64_t before = test_support::alloc_count();
  test_support::arm_alloc_counter(true);
  for (int i = 0; i < 1000; ++i) replan(20 + i);
  test_support::arm_alloc_counter(false);
  const std::uint64_t allocs = test_support::alloc_count() - before;
  EXPECT_EQ(allocs, 0u);
  // The measured states are half_sitting with noise at every time of the task (meaningless for
  // the later phases), and some solves may fail; the window is re-seeded after a failure and
  // whenever the sweep wraps round (time goes back, 3 times here), and that path must not
  // allocate either. Tracking is tested elsewhere.
  std::printf("[ replan alloc ] %d failed solves of 1000 (re-seeded)\n", failures);
  EXPECT_EQ(targets, 500);  // the target update ran on every replan (counted on the direct ones)
  EXPECT_GT(policy.n_knots, 90);
}

// The product's set-up (makePlannedController: a reference plan, tracking models, the reference's
// accelerations in the state prediction, the re-solver's thread waiting): 1,000 replans along the
// plan's own states with 1 mm / 1 mrad of noise, the camera seeing the task's targets from them,
// sweeping the whole task (every phase, both impacts, the hand's early touch-down, the hand on
// the table, the visual phase) and starting a new run (reset) where the sweep wraps round. The
// targets do not move, so no re-solve runs: its solve allocates, on its own thread, by design.
TEST(ReplanAlloc, ThousandReplansTrackingAReferenceAllocateNothing) {
  const mpc::Task task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
  mpc::RecedingHorizonOptions o;
  o.threads = 2;
  o.max_iter = 1;
  o.latency_compensation = true;
  o.compensated_delay_s = 0.03;  // fixed: the touch-downs (within 0.5 mm) do not depend on the host's speed
  mpc::PlannedController planned = mpc::makePlannedController(task, o, 4);
  mpc::RecedingHorizonController& ctrl = *planned.controller;
  const mpc::Plan& plan = *planned.plan;
  const auto& m = ctrl.models();
  const int nq = m.robot->nq, nv = m.robot->nv;
  // Replan times every 30 ms, each at its node's planned state with noise, and its frame.
  std::mt19937 gen(9);
  std::normal_distribution<double> n01;
  std::vector<double> ts;
  std::vector<runtime::io::MeasuredState> xs;
  std::vector<runtime::io::ImageFeatures> fs;
  // The hand touches down 0.1 s early: the measured state stays the plan's just after the
  // hand's impact (without noise: the touch is within 0.5 mm) until the planned impact.
  const int hand_impact = m.timeline.impactOf(task.hand_contact_name);
  const double t_hand_impact = m.timeline.node(hand_impact).t;
  for (int i = 0; i < m.timeline.size(); i += 3) {
    if (m.timeline.node(i).impulse) continue;
    const double t = m.timeline.node(i).t;
    const bool touched_early = t >= t_hand_impact - 0.1 && t < t_hand_impact;
    Eigen::VectorXd dx(m.state->ndx()), x(m.state->nx());
    for (int k = 0; k < dx.size(); ++k) dx[k] = touched_early ? 0.0 : 0.001 * n01(gen);
    m.state->integrate(plan.xs[touched_early ? hand_impact + 1 : i], dx, x);
    runtime::io::MeasuredState ms(nq, nv, m.robot->nu);
    ms.t = t;
    ms.q = x.head(nq);
    ms.v = x.tail(nv);
    ts.push_back(t);
    xs.push_back(ms);
    fs.push_back(rh_test::featuresAt(task, m, plan.xs[i].head(nq), t));
  }
  const int per_sweep = static_cast<int>(ts.size());
  runtime::io::Policy policy = ctrl.make_policy();
  int failures = 0;
  int touch_downs = 0;  // replans that moved the timeline to a measured touch-down
  auto replan = [&](int i) {
    const int k = i % per_sweep;
    if (k == 0) ctrl.reset(xs[0]);  // a new run, as talos_sim starts one
    const double shift = ctrl.timeShift();
    failures += ctrl.replan(xs[k], fs[k], policy) == runtime::io::ReplanStatus::kFailed;
    touch_downs += ctrl.timeShift() != shift;
  };
  for (int i = 0; i < per_sweep; ++i) replan(i);  // warm-up: one sweep
  failures = 0;
  touch_downs = 0;
  const std::uint64_t before = test_support::alloc_count();
  test_support::arm_alloc_counter(true);
  for (int i = 0; i < 1000; ++i) replan(per_sweep + i);
  test_support::arm_alloc_counter(false);
  const std::uint64_t allocs = test_support::alloc_count() - before;
  std::printf("[ replan alloc ] tracking a reference: %d replans a sweep, %d failed of 1000, %d touch-downs\n",
              per_sweep, failures, touch_downs);
  EXPECT_EQ(allocs, 0u);
  EXPECT_EQ(failures, 0);
  EXPECT_GT(touch_downs, 0);
  EXPECT_EQ(ctrl.referenceUpdates(), 0);  // no re-solve ran
}
