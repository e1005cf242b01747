// Dynamics cross-checks of the free-floating robot (no contact, no limits), for the same
// torques (zero-order hold at 10 ms, the DDP's control period):
//   * generated forward_dynamics vs ODE's acceleration over 10 steps of 1e-4 to 1e-6 s,
//   * ODE's 0.5 s trajectory vs the CVODE reference of the generated dynamics,
//   * the DDP's discrete models (the runtime's flight-phase ContactActionModel at dt = 10 ms,
//     semi-implicit Euler and RK4 on the manifold) vs the same CVODE reference.
// A model error in either the generated code or the simulator's bodies shows in all three.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstdio>

#include "robots/talos/kernels.hpp"
#include "runtime/multibody/multibody_action.hpp"
#include "runtime/talos/talos_binding.hpp"
#include "sim/cvode_reference.hpp"
#include "sim_test_support.hpp"

namespace {

using namespace sim_test;
namespace rt = robots::talos;

constexpr double kHorizon = 0.5, kControlDt = 0.01;
constexpr int kKnots = 50;

// Joint torques per 10 ms knot: each joint's own mass-matrix diagonal times an acceleration of
// 2 rad/s^2 amplitude (so light wrists and heavy hips move alike), smooth in time, distinct phases.
Eigen::VectorXd knot_torque(int k) {
  static const Eigen::VectorXd scale = [] {
    Eigen::VectorXd q = sim_test::inputs().half_sitting, M(rt::nv * rt::nv);
    rt::crba(q.data(), M.data());
    Eigen::VectorXd s(rt::nj);
    for (int j = 0; j < rt::nj; ++j) s[j] = 2.0 * M[(6 + j) * rt::nv + 6 + j];
    return s;
  }();
  Eigen::VectorXd tau(rt::nj);
  for (int j = 0; j < rt::nj; ++j)
    tau[j] = scale[j] * std::sin(2.0 * M_PI * (1.0 + 0.1 * j) * k * kControlDt + 0.7 * j);
  return tau;
}

void initial_state(Eigen::VectorXd& q, Eigen::VectorXd& v) {
  std::mt19937 rng(11);
  random_state(rng, q, v, 0.3);
}

// Tangent-space distance of two states: ||q1 (-) q0||_inf, ||v1 - v0||_inf.
std::pair<double, double> state_error(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0, const Eigen::VectorXd& q1,
                                      const Eigen::VectorXd& v1) {
  Eigen::VectorXd dq(rt::nv);
  rt::difference(q0.data(), q1.data(), dq.data());
  return {dq.lpNorm<Eigen::Infinity>(), (v1 - v0).lpNorm<Eigen::Infinity>()};
}

struct Trajectory {
  std::vector<Eigen::VectorXd> q, v;  // at the knots 0..kKnots
};

Trajectory cvode_trajectory() {
  Eigen::VectorXd q, v;
  initial_state(q, v);
  sim::talos::CvodeReference ref(q, v);
  Trajectory tr{{q}, {v}};
  for (int k = 0; k < kKnots; ++k) {
    ref.set_torque(knot_torque(k));
    ref.advance_to((k + 1) * kControlDt);
    ref.state(q, v);
    tr.q.push_back(q);
    tr.v.push_back(v);
  }
  return tr;
}

const Trajectory& reference() {
  static const Trajectory tr = cvode_trajectory();
  return tr;
}

Trajectory ode_trajectory(double dt, const sim::RobotDescription& robot = inputs().robot) {
  auto world = std::make_unique<sim::World>(robot, inputs().boxes, &inputs().srdf, free_floating(dt), sim::talos::joint_names());
  Eigen::VectorXd q, v;
  initial_state(q, v);
  world->set_state(q, v);
  Trajectory tr{{q}, {v}};
  const int sub = int(std::lround(kControlDt / dt));
  for (int k = 0; k < kKnots; ++k) {
    const Eigen::VectorXd tau = knot_torque(k);
    for (int s = 0; s < sub; ++s) world->step(tau);
    world->get_state(q, v);
    tr.q.push_back(q);
    tr.v.push_back(v);
  }
  return tr;
}

std::pair<double, double> max_error(const Trajectory& a, const Trajectory& b) {
  double eq = 0, ev = 0;
  for (size_t k = 0; k < a.q.size(); ++k) {
    const auto [dq, dv] = state_error(a.q[k], a.v[k], b.q[k], b.v[k]);
    eq = std::max(eq, dq);
    ev = std::max(ev, dv);
  }
  return {eq, ev};
}

// ODE enforces the hinges at velocity level at the current configuration, so the velocity-product
// (Coriolis, centripetal) accelerations of the joint coordinates enter one step late. The
// acceleration is therefore the slope of v over steps 1..N, not over the first step alone. The
// hinges' drift correction (ERP) is off: its velocity bias does not vanish with the step.
double ode_acceleration_error(const sim::RobotDescription& robot, double h) {
  Eigen::VectorXd q, v;
  initial_state(q, v);
  const Eigen::VectorXd tau_j = knot_torque(3);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(rt::nv), a(rt::nv);
  tau.tail(rt::nj) = tau_j;
  rt::forward_dynamics(q.data(), v.data(), tau.data(), a.data());
  constexpr int kSteps = 11;
  sim::WorldConfig cfg = free_floating(h);
  cfg.joint_erp = 0.0;
  sim::World world(robot, inputs().boxes, &inputs().srdf, cfg, sim::talos::joint_names());
  world.set_state(q, v);
  Eigen::VectorXd q1(rt::nq), v1(rt::nv), vN(rt::nv);
  world.step(tau_j);
  world.get_state(q1, v1);
  for (int s = 1; s < kSteps; ++s) world.step(tau_j);
  world.get_state(q1, vN);
  const Eigen::VectorXd a_ode = (vN - v1) / ((kSteps - 1) * h);
  return (a_ode - a).norm() / a.norm();
}

TEST(FreeFloating, GeneratedForwardDynamicsMatchesOdeOverAShortHorizon) {
  for (double h : {1e-4, 1e-5, 1e-6}) {
    const double rel = ode_acceleration_error(inputs().robot, h);
    std::printf("[ figures ] h = %.0e s, 10 steps: |a_ode - a_generated| / |a_generated| = %.2e\n", h, rel);
    RecordProperty(fmt::format("accel_rel_err_h{:.0e}", h), std::to_string(rel));
    // First order in h: 3.2e-4, 3.2e-5, 3.6e-6 measured (with ERP 0.2: 6.4e-4, 4.3e-4, 3.9e-4).
    EXPECT_LT(rel, 10.0 * h) << "h = " << h;
  }
}

// Both comparisons are sharp enough to see a model error: 1 % more mass and inertia on one thigh.
TEST(FreeFloating, ComparisonsDetectAOnePercentMassError) {
  sim::RobotDescription wrong = inputs().robot;
  for (auto& b : wrong.bodies)
    if (b.name == "leg_left_3_link") b.mass *= 1.01, b.inertia *= 1.01;
  const double rel = ode_acceleration_error(wrong, 1e-5);
  const auto [eq, ev] = max_error(ode_trajectory(1e-4, wrong), reference());
  std::printf("[ figures ] leg_left_3_link 1 %% heavier: short-horizon %.2e, trajectory max |q err| %.2e, |v err| %.2e\n",
              rel, eq, ev);
  EXPECT_GT(rel, 1e-4);  // the bound the true model meets at h = 1e-5 (3.2e-5 measured; this: 5.7e-4)
  EXPECT_GT(eq, 2e-3);   // the bound OdeTrajectoryMatchesCvodeReference holds the true model to
}

TEST(FreeFloating, OdeTrajectoryMatchesCvodeReference) {
  const Trajectory& ref = reference();
  // The excitation is not vacuous: the state moves far more than the errors below.
  const auto [mq, mv] = state_error(ref.q.front(), ref.v.front(), ref.q.back(), ref.v.back());
  EXPECT_GT(mq, 0.1);
  EXPECT_GT(mv, 0.5);
  double prev_q = 0.0;
  for (double dt : {1e-3, 1e-4}) {
    const auto [eq, ev] = max_error(ode_trajectory(dt), ref);
    std::printf("[ figures ] ODE dt = %.0e s vs CVODE over %.1f s: max |q err| = %.2e rad/m, max |v err| = %.2e (state moved %.2f, %.2f)\n",
                dt, kHorizon, eq, ev, mq, mv);
    RecordProperty(dt > 5e-4 ? "ode_1ms_q_err" : "ode_0.1ms_q_err", std::to_string(eq));
    EXPECT_LT(eq, dt > 5e-4 ? 2e-2 : 2e-3);
    EXPECT_LT(ev, dt > 5e-4 ? 2e-1 : 2e-2);
    if (prev_q > 0) {
      EXPECT_LT(eq, 0.3 * prev_q);
    }
    prev_q = eq;
  }
}

// The runtime's model of a flight node (no contact, no cost) stepped over the knots.
Trajectory discrete_trajectory(runtime::Integrator integrator) {
  const auto robot = runtime::talos::makeBinding();
  const runtime::ContactActionModel model(runtime::talos::makeState(), robot, "",
                                          std::make_shared<runtime::CostStack>(2 * rt::nv, rt::nj), kControlDt,
                                          Eigen::Vector2d::Zero(), Eigen::VectorXd(), integrator);
  auto data = model.createData(rt::nj);
  Eigen::VectorXd q, v, x(rt::nq + rt::nv);
  initial_state(q, v);
  x << q, v;
  Trajectory tr{{q}, {v}};
  for (int k = 0; k < kKnots; ++k) {
    model.calc(*data, x, knot_torque(k));
    x = data->xnext;
    tr.q.push_back(x.head(rt::nq));
    tr.v.push_back(x.tail(rt::nv));
  }
  return tr;
}

TEST(FreeFloating, DiscreteDdpModelsMatchCvodeReference) {
  const Trajectory& ref = reference();
  const auto [eq, ev] = max_error(discrete_trajectory(runtime::Integrator::SemiImplicitEuler), ref);
  const auto [rq, rv] = max_error(discrete_trajectory(runtime::Integrator::RK4), ref);
  std::printf("[ figures ] discrete models at dt = 10 ms vs CVODE over %.1f s: semi-implicit Euler max |q err| = %.2e, "
              "max |v err| = %.2e; RK4 %.2e, %.2e\n",
              kHorizon, eq, ev, rq, rv);
  RecordProperty("ddp_10ms_q_err", std::to_string(eq));
  RecordProperty("ddp_10ms_v_err", std::to_string(ev));
  RecordProperty("ddp_rk4_10ms_q_err", std::to_string(rq));
  RecordProperty("ddp_rk4_10ms_v_err", std::to_string(rv));
  EXPECT_LT(eq, 0.2);
  EXPECT_LT(ev, 2.0);
  // Measured: Euler 0.109 / 1.62, RK4 5.9e-5 / 3.0e-4 (1,900 and 5,500 times smaller).
  EXPECT_LT(rq, 2e-4);
  EXPECT_LT(rv, 1e-3);
}

}  // namespace
