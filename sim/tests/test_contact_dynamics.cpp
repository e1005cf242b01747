// Dynamics cross-check in contact: the robot standing on both soles in ODE against the generated
// contact-constrained dynamics of feet_2x6d (rigid 6D contacts), for the same torques held for
// 0.1 s: half_sitting's quasi-static torques plus 10 N m on both hips' roll and pitch joints.
// The MPC plans with the generated model; ODE is the plant: a model error in either, or a
// contact that yields where the model's holds, shows here.
#include <gtest/gtest.h>

#include <cstdio>

#include "mpc/quasi_static.hpp"
#include "robots/talos/kernels.hpp"
#include "runtime/talos/talos_binding.hpp"
#include "sim_test_support.hpp"

namespace {

using namespace sim_test;
namespace rt = robots::talos;

constexpr double kHorizon = 0.1;

// The generated contact dynamics integrated (semi-implicit Euler on the manifold, 0.1 ms) with
// Baumgarte gains that hold the soles where they start.
void model_motion(const runtime::ContactSetBinding& set, const Eigen::VectorXd& tau_j, Eigen::VectorXd& q,
                  Eigen::VectorXd& v) {
  constexpr double dt = 1e-4;
  const double gains[2] = {100.0, 20.0};
  Eigen::VectorXd ref(set.n_ref), X(12 * rt::n_frames), tau = Eigen::VectorXd::Zero(rt::nv), a(rt::nv),
      lambda(set.nc), q_next(rt::nq), dq(rt::nv);
  rt::frame_placements(q.data(), X.data());
  ref << X.segment(0, 12), X.segment(12, 12);  // left_sole_link, right_sole_link: [p, R col-major]
  tau.tail(rt::nj) = tau_j;
  for (int i = 0; i < static_cast<int>(std::lround(kHorizon / dt)); ++i) {
    set.dynamics(q.data(), v.data(), tau.data(), gains, ref.data(), a.data(), lambda.data());
    v += dt * a;
    dq = dt * v;
    rt::integrate(q.data(), dq.data(), q_next.data());
    q = q_next;
  }
}

TEST(ContactDynamics, DoubleSupportMovesAsTheGeneratedModel) {
  ASSERT_STREQ(rt::frame_names[0], "left_sole_link");
  ASSERT_STREQ(rt::frame_names[1], "right_sole_link");
  const auto binding = runtime::talos::makeBinding();
  const runtime::ContactSetBinding* set = binding->contactSet("feet_2x6d");
  ASSERT_NE(set, nullptr);
  Eigen::VectorXd q0 = inputs().half_sitting;
  q0[2] -= sim::talos::sole_height(q0);
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(rt::nv);
  Eigen::VectorXd tau = mpc::quasiStaticTorques(*binding, set, &rt::gravity, q0);
  for (const int j : {1, 2, 7, 8}) tau[j] += 10.0;  // leg_{left,right}_{2,3}: hip roll and pitch

  sim::WorldConfig cfg;
  cfg.table.enabled = false;
  cfg.self_collision = false;
  cfg.joint_limits = false;
  auto world = make_world(cfg);
  world->set_state(q0, v0);
  for (int i = 0; i < static_cast<int>(std::lround(kHorizon / cfg.dt)); ++i) world->step(tau);
  Eigen::VectorXd q_ode(rt::nq), v_ode(rt::nv);
  world->get_state(q_ode, v_ode);

  Eigen::VectorXd q_model = q0, v_model = v0;
  model_motion(*set, tau, q_model, v_model);

  Eigen::VectorXd d_ode(rt::nv), d_model(rt::nv);
  rt::difference(q0.data(), q_ode.data(), d_ode.data());
  rt::difference(q0.data(), q_model.data(), d_model.data());
  std::printf("[ figures ] 0.1 s, motion ODE / model: base xyz %+.4f/%+.4f %+.4f/%+.4f %+.4f/%+.4f m, "
              "base rotation %+.4f/%+.4f %+.4f/%+.4f %+.4f/%+.4f rad\n",
              d_ode[0], d_model[0], d_ode[1], d_model[1], d_ode[2], d_model[2], d_ode[3], d_model[3], d_ode[4],
              d_model[4], d_ode[5], d_model[5]);
  std::printf("[ figures ] legs ODE / model (rad):");
  for (int j = 0; j < 12; ++j) std::printf(" %+.4f/%+.4f", d_ode[6 + j], d_model[6 + j]);
  std::printf("\n");
  // 2 % measured (the hip pitches move 0.26 rad); ODE's soft soles sink and yield a little.
  EXPECT_LT((d_ode - d_model).lpNorm<Eigen::Infinity>(), 0.05 * d_model.lpNorm<Eigen::Infinity>());
  EXPECT_GT(d_model.segment(6, 12).lpNorm<Eigen::Infinity>(), 0.1);  // the push moves the legs
}

}  // namespace
