// The closed loop end to end on short runs of the paper scenario: with the baseline hold
// controller (head pitched down to see the table's targets) the robot stands, its feet do not
// slip, the camera sees every point, the replans happen at frame rate; the receding-horizon DDP
// moves the CoM over the right foot; and the 1 kHz path (world step, drivers, policy
// evaluation, camera, replan) does not allocate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "alloc_counter.hpp"
#include "firmware_bridge/bus_config.hpp"
#include "mpc/planned_controller.hpp"
#include "mpc/task.hpp"
#include "sim/camera.hpp"
#include "sim/closed_loop.hpp"
#include "sim/hold_controller.hpp"
#include "sim/joint_drivers.hpp"
#include "sim/policy_follower.hpp"
#include "sim/scenario.hpp"
#include "sim_test_support.hpp"

namespace {

using namespace sim_test;
namespace rt = robots::talos;

Eigen::VectorXd looking_down() {
  Eigen::VectorXd q = inputs().half_sitting;
  q[7 + 30] = 0.6;  // head_1_joint (pitch, positive down)
  return q;
}

sim::talos::RunOptions options(double duration) {
  sim::talos::RunOptions o;
  o.duration = duration;
  return o;
}

// The robot's files and the bus config, loaded once for every test.
const sim::talos::RunInputs& runInputs() {
  static const sim::talos::RunInputs in = sim::talos::load_run_inputs(inputs().paths, SIM_BUS_CONFIG);
  return in;
}

TEST(ClosedLoop, HoldControllerStandsAndSeesTheTargets) {
  ASSERT_STREQ(rt::joint_names[30], "head_1_joint");
  const sim::Scenario sc = sim::load_scenario("paper", SIM_TALOS_TASK_DIR);
  sim::talos::HoldController hold(looking_down(), {});
  sim::talos::RunLog log;
  const sim::talos::Metrics m = sim::talos::run_closed_loop(sc, hold, options(3.0), runInputs(), log);
  std::printf("[ figures ] 3 s hold: fell %d, base z min %.4f m, foot slip %.2e m, seen %d/%d, replans %d, rt factor %.2f\n",
              m.fell, m.base_height_min, m.foot_slip_m, m.points_seen_final, m.n_points, m.replans, m.sim_realtime_factor);
  EXPECT_FALSE(m.fell) << m.fall_reason;
  EXPECT_GT(m.base_height_min, 0.95);
  EXPECT_LT(m.foot_slip_m, 1e-3);
  EXPECT_EQ(m.points_seen_final, m.n_points);
  EXPECT_NEAR(m.replans, 90, 2);  // one per 30 Hz frame
  EXPECT_FALSE(m.task_success);   // holding still does not reach the table
  EXPECT_EQ(m.hand_touchdown_time, -1.0);
  EXPECT_EQ(m.hand_force_peak_time, -1.0);
  EXPECT_EQ(log.rows.size(), 300u);
}

// Wall-clock mode: the controller on its own thread, the sim paced by the wall clock (never ahead
// of it), and the same outcome as lock-step for a controller whose replans are instant.
TEST(ClosedLoop, WallClockRunIsPacedByTheWallAndReplansOnItsThread) {
  const sim::Scenario sc = sim::load_scenario("paper", SIM_TALOS_TASK_DIR);
  sim::talos::HoldController hold(looking_down(), {});
  sim::talos::RunOptions o = options(1.0);
  o.clock = sim::talos::ClockMode::kWallClock;
  sim::talos::RunLog log;
  const sim::talos::Metrics m = sim::talos::run_closed_loop(sc, hold, o, runInputs(), log);
  std::printf("[ figures ] 1 s wall-clock hold: %.2f s wall, rt factor %.2f, replans %d\n", m.wall_time,
              m.sim_realtime_factor, m.replans);
  EXPECT_FALSE(m.fell) << m.fall_reason;
  EXPECT_GE(m.wall_time, m.sim_time - 1e-3) << "the sim ran ahead of the wall clock";
  EXPECT_GT(m.replans, 20);  // at most 30 frames in 1 s; a frame waits while a replan runs
  EXPECT_EQ(m.points_seen_final, m.n_points);
}

TEST(ClosedLoop, PushedHardTheHoldControllerFalls) {  // the fall detector is not vacuous
  sim::Scenario sc = sim::load_scenario("paper", SIM_TALOS_TASK_DIR);
  sc.push_force = Eigen::Vector3d(0.0, 600.0, 0.0);
  sc.push_time = 0.2;
  sc.push_duration = 0.3;
  sim::talos::HoldController hold(looking_down(), {});
  sim::talos::RunLog log;
  const sim::talos::Metrics m = sim::talos::run_closed_loop(sc, hold, options(3.0), runInputs(), log);
  std::printf("[ figures ] 600 N x 0.3 s push: fell %d (%s at %.2f s)\n", m.fell, m.fall_reason.c_str(), m.fall_time);
  EXPECT_TRUE(m.fell);
}

// The receding-horizon DDP in the loop on the first phase of the paper scenario (the CoM moves
// over the right foot in double support, 1.2 s): the robot stays up, its feet stay put (the slip
// metric, and the log's soles) and its CoM moves 5+ cm right, within 1 cm of the policy's nominal
// CoM (the log's com_ref).
TEST(ClosedLoop, MpcShiftsTheComOverTheRightFoot) {
  const sim::Scenario sc = sim::load_scenario("paper", SIM_TALOS_TASK_DIR);
  mpc::PlannedController planned = mpc::makePlannedController(mpc::loadTask(sc.task_file), {});
  sim::talos::RunLog log;
  const sim::talos::Metrics m = sim::talos::run_closed_loop(sc, *planned.controller, options(1.2), runInputs(), log);
  const auto col = [&](const char* name) {
    return size_t(std::find(log.columns.begin(), log.columns.end(), name) - log.columns.begin());
  };
  const size_t com_y = col("com_y"), ref_y = col("com_ref_y");
  ASSERT_LT(ref_y, log.columns.size());
  double err_max = 0, sole_moved = 0;
  for (const auto& row : log.rows) {
    err_max = std::max(err_max, std::abs(row[com_y] - row[ref_y]));
    for (const char* sole : {"lsole_x", "lsole_z", "rsole_x", "rsole_z"}) {
      ASSERT_LT(col(sole), log.columns.size()) << sole;
      sole_moved = std::max(sole_moved, std::abs(row[col(sole)] - log.rows.front()[col(sole)]));
    }
  }
  EXPECT_LT(sole_moved, 2e-3) << "the soles' logged positions, both feet on the floor";
  const double moved = log.rows.front()[com_y] - log.rows.back()[com_y];
  std::printf("[ figures ] 1.2 s mpc: fell %d, CoM moved %.4f m right (|CoM - ref| max %.4f m), foot slip %.2e m, "
              "replans %d (%d failed), replan p50 %.1f ms p99 %.1f ms\n",
              m.fell, moved, err_max, m.foot_slip_m, m.replans, m.failed_replans, m.replan_ms_p50, m.replan_ms_p99);
  EXPECT_FALSE(m.fell) << m.fall_reason;
  EXPECT_GT(moved, 0.05);
  EXPECT_LT(err_max, 0.01);
  // The boxes' self-contacts, pair by pair, agree with the steps that had any.
  ASSERT_FALSE(m.self_contacts.empty());
  long previous = m.self_contacts.front().steps, total = 0;
  for (const auto& c : m.self_contacts) {
    EXPECT_NE(c.a, c.b);
    EXPECT_GE(c.first_time, 0.0);
    EXPECT_LE(c.first_time, 1.2);
    EXPECT_GT(c.peak_force_n, 0.0);
    EXPECT_LE(c.steps, previous) << "most steps first";
    previous = c.steps;
    total += c.steps;
  }
  EXPECT_LE(m.self_contacts.front().steps, m.self_contact_steps);
  EXPECT_GE(total, m.self_contact_steps);
  EXPECT_LT(m.foot_slip_m, 5e-3);
  EXPECT_EQ(m.failed_replans, 0);
  // Each replan's report: converged at once (no line search), or one box-FDDP iteration whose
  // line search ran and, in this phase, mostly took a step.
  int stepped = 0, without_step = 0;
  for (const auto& r : log.replans) {
    EXPECT_GT(r.report.cost, 0.0);
    if (r.report.iterations == 0) {
      EXPECT_EQ(r.status, int(runtime::io::ReplanStatus::kOk));
      EXPECT_EQ(r.report.line_search_trials, 0);
      continue;
    }
    EXPECT_EQ(r.report.iterations, 1);
    EXPECT_GE(r.report.line_search_trials, 1);
    EXPECT_GE(r.report.step, 0.0);
    EXPECT_LE(r.report.step, 1.0);
    stepped += r.report.step > 0;
    without_step += r.report.step == 0;
  }
  EXPECT_EQ(m.replans_without_step, without_step);
  EXPECT_GT(stepped, m.replans / 2);
}

// With a fixed output latency a lock-step run does not depend on the host's load: run twice
// with one controller (reset by the loop), the logs are the same to the bit; and the latency
// is what delays the policy (another one gives another run, each plan at least that old). An
// output schedule of the same length gives the same run unless a replan overran it.
TEST(ClosedLoop, FixedOutputLatencyMakesLockStepRunsRepeatable) {
  const sim::Scenario sc = sim::load_scenario("paper", SIM_TALOS_TASK_DIR);
  mpc::RecedingHorizonOptions mpc_opt;
  mpc_opt.latency_compensation = true;
  mpc_opt.compensated_delay_s = 0.02;
  mpc::PlannedController planned = mpc::makePlannedController(mpc::loadTask(sc.task_file), mpc_opt);
  constexpr double kSchedule = 0.03;  // s, run 3's; run 2's fixed latency
  sim::talos::RunLog logs[4];
  for (int i = 0; i < 4; ++i) {
    sim::talos::RunOptions o = options(0.6);
    o.output_latency_s = i < 2 ? 0.02 : i == 2 ? kSchedule : -1.0;
    o.output_schedule_s = kSchedule;  // used by run 3 only
    const sim::talos::Metrics m = sim::talos::run_closed_loop(sc, *planned.controller, o, runInputs(), logs[i]);
    EXPECT_FALSE(m.fell) << m.fall_reason;
  }
  ASSERT_EQ(logs[0].rows.size(), logs[1].rows.size());
  EXPECT_TRUE(logs[0].rows == logs[1].rows) << "two runs at the same fixed latency differ";
  EXPECT_FALSE(logs[0].rows == logs[2].rows);
  const size_t age = size_t(std::find(logs[0].columns.begin(), logs[0].columns.end(), "plan_age") - logs[0].columns.begin());
  ASSERT_LT(age, logs[0].columns.size());
  for (int i : {0, 2, 3}) {
    double age_min = 1.0;
    for (const auto& row : logs[i].rows)
      if (row[0] > 0.1) age_min = std::min(age_min, row[age]);
    EXPECT_GE(age_min, (i == 0 ? 0.02 : kSchedule) - 1e-9) << "run " << i;
  }
  // The schedule's run is the fixed latency's until the first replan that overran it (if any)
  // delivers late: to the bit, row by row.
  double compute_max = 0.0, overrun_at = 1e9;
  for (const auto& r : logs[3].replans) {
    compute_max = std::max(compute_max, r.compute_ms);
    if (r.compute_ms > 1e3 * kSchedule) overrun_at = std::min(overrun_at, r.t);
  }
  std::printf("[ figures ] 30 ms output schedule: slowest replan %.1f ms\n", compute_max);
  ASSERT_EQ(logs[3].rows.size(), logs[2].rows.size());
  size_t same = 0;
  while (same < logs[2].rows.size() && logs[3].rows[same] == logs[2].rows[same]) ++same;
  const double differs_at = same < logs[2].rows.size() ? logs[2].rows[same][0] : 1e9;
  EXPECT_GE(differs_at, std::min(overrun_at + kSchedule, 1e9) - 1e-9) << "the runs part before any replan overran";
}

// The per-tick work of the loop, warm, allocates nothing.
TEST(ClosedLoop, OneKilohertzPathIsAllocationFree) {
  const auto& in = inputs();
  sim::Scenario sc = sim::load_scenario("paper", SIM_TALOS_TASK_DIR);
  sim::World world(in.robot, in.boxes, &in.srdf, sc.world, sim::talos::joint_names());
  sim::JointDriverBank drivers(fb::load_config(SIM_BUS_CONFIG, in.paths.urdf), sim::talos::joint_names());
  sim::Camera camera(sc.camera, sc.points_W);
  sim::talos::PolicyFollower follower(drivers.joint_limits());
  sim::talos::HoldController hold(looking_down(), {});
  Eigen::VectorXd q = in.half_sitting, v = Eigen::VectorXd::Zero(rt::nv), tau = Eigen::VectorXd::Zero(rt::nj);
  q[2] -= sim::talos::sole_height(q);
  world.set_state(q, v);
  runtime::io::MeasuredState x(rt::nq, rt::nv, rt::nj);
  runtime::io::ImageFeatures f;
  runtime::io::Policy policy = hold.make_policy();
  std::vector<fb::Setpoint> sp(static_cast<size_t>(rt::nj));
  const sim::LinkPlacement cam = in.robot.link("rgbd_rgb_optical_frame");
  drivers.enable(0);
  const std::vector<char> no_skip(in.robot.bodies.size(), 0);
  double clearance = 0.0;
  auto tick = [&](long i) {
    const double t = double(i) * sc.world.dt;
    world.get_state(q, v);
    camera.update(t, world.body_pose(cam.body) * cam.X_body_link);
    if (i % 2 == 0) {
      x.t = t, x.q = q, x.v = v, x.tau = tau;
      if (camera.poll(f)) hold.replan(x, f, policy);
      if (follower.evaluate(policy, t, q, v, sp)) drivers.send(t, sp);
    }
    drivers.step(uint64_t(t * 1e6), q.tail(rt::nj), v.tail(rt::nj), tau);
    world.step(tau);
    clearance += world.table_clearance(no_skip).distance;  // the outcome's per-step check
  };
  x.q = q;
  hold.replan(x, f, policy);
  long i = 0;
  for (; i < 2000; ++i) tick(i);  // 1 s warm-up: contact set and ODE's arenas settle
  const uint64_t before = test_support::alloc_count();
  test_support::arm_alloc_counter(true);
  for (; i < 3000; ++i) tick(i);
  test_support::arm_alloc_counter(false);
  const uint64_t n = test_support::alloc_count() - before;
  std::printf("[ figures ] heap allocations over 0.5 s of the warm loop: %llu\n", static_cast<unsigned long long>(n));
  EXPECT_EQ(n, 0u);
  EXPECT_GT(clearance, 0.0);
}

}  // namespace
