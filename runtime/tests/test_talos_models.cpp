// TALOS action models: Fx, Fu, Lx, Lu against central differences on the manifold
// (checkDerivatives) for every contact set, flight, the impulse nodes and the terminal node, with
// a cost stack holding every residual type; the Gauss-Newton Lxx, Lxu, Luu against differences
// of the analytic gradient at a point where every residual vanishes (there Gauss-Newton is the
// exact Hessian).
#include <gtest/gtest.h>

#include "runtime/numdiff.hpp"
#include "talos_fixture.hpp"

using namespace runtime;

namespace {

// Every residual type; references picked so that most terms are active at random states.
std::shared_ptr<CostStack> everything(const rt_talos::Talos& t, int nu, const VectorXd& x_ref) {
  auto c = std::make_shared<CostStack>(2 * t.nv(), nu);
  const int nv = t.nv();
  c->add("state", std::make_shared<ResidualState>(t.state, x_ref), 0.1,
         Activation::weightedQuadratic(VectorXd::LinSpaced(2 * nv, 0.5, 2.0)));
  if (nu > 0) {
    c->add("control", std::make_shared<ResidualControl>(VectorXd::Zero(nu)), 1e-3);
    c->add("torque_limits", std::make_shared<ResidualControl>(VectorXd::Zero(nu)), 10.0,
           Activation::barrier(-0.1 * t.robot->effort_limit, 0.1 * t.robot->effort_limit));
  }
  c->add("joint_limits", std::make_shared<ResidualJointPosition>(*t.robot), 100.0,
         Activation::barrier(0.5 * t.robot->joint_lower, 0.5 * t.robot->joint_upper));
  c->add("velocity_limits", std::make_shared<ResidualJointVelocity>(*t.robot), 10.0,
         Activation::barrier(-0.1 * t.robot->velocity_limit, 0.1 * t.robot->velocity_limit));
  c->add("com", std::make_shared<ResidualCoM>(Eigen::Vector3d(0.05, 0.0, 0.85)), 100.0);
  c->add("hand", std::make_shared<ResidualFramePlacement>(t.frame("wrist_right_ft_tool_link"),
                                                           Eigen::Vector3d(0.4, -0.3, 1.0), Eigen::Matrix3d::Identity()),
         10.0);
  c->add("left_hand", std::make_shared<ResidualFrameTranslation>(t.frame("wrist_left_ft_tool_link"),
                                                                  Eigen::Vector3d(0.3, 0.3, 0.9)), 1.0);
  c->add("foot_velocity", std::make_shared<ResidualFrameVelocity>(*t.robot, t.frame("left_sole_link"),
                                                                   Eigen::Matrix<double, 6, 1>::Zero()), 1.0);
  for (const char* f : {"left_sole_link", "right_sole_link", "wrist_right_ft_tool_link"}) {
    c->add(std::string("unilateral_") + f, std::make_shared<ResidualContactNormalForce>(t.frame(f)), 1e-2,
           Activation::barrier(VectorXd::Constant(1, 500.0), VectorXd::Constant(1, 1e9)));
    c->add(std::string("cone_") + f, std::make_shared<ResidualFrictionCone>(t.frame(f), 0.1), 1e-2,
           Activation::barrier(VectorXd::Constant(5, -1e9), VectorXd::Zero(5)));
  }
  Eigen::Matrix3Xd P(3, 3);
  P << 2.0, 2.5, 3.0, 0.3, -0.2, 0.0, 1.2, 1.5, 0.8;
  c->add("visual", std::make_shared<ResidualVisualPoints>(t.frame("rgbd_rgb_optical_frame"), P,
                                                           VectorXd::Constant(6, 250.0)), 1e-4);
  return c;
}

void expectExact(const DerivativeErrors& e, const std::string& what) {
  EXPECT_LT(e.Fx, 1e-6) << what;
  EXPECT_LT(e.Fu, 1e-6) << what;
  EXPECT_LT(e.Lx, 1e-6) << what;
  EXPECT_LT(e.Lu, 1e-6) << what;
  std::printf("%-32s Fx %.1e Fu %.1e Lx %.1e Lu %.1e\n", what.c_str(), e.Fx, e.Fu, e.Lx, e.Lu);
}

}  // namespace

static void expectContactModelsExact(Integrator integrator, const std::string& name, unsigned seed) {
  const rt_talos::Talos t;
  std::mt19937 g(seed);
  for (const std::string set : {"feet_2x6d", "right_foot_6d", "left_foot_6d", "feet_2x6d_right_hand_3d", ""}) {
    for (int trial = 0; trial < 2; ++trial) {
      const VectorXd x = t.randomState(g), u = t.randomControl(g);
      VectorXd ref = t.contactRef(set, t.randomState(g, 0.05).head(t.nq()));  // contacts off their references
      ContactActionModel m(t.state, t.robot, set, everything(t, t.nu(), t.randomState(g)), 0.01,
                           Eigen::Vector2d(25, 10), ref, integrator);
      expectExact(checkDerivatives(m, x, u), name + " contact " + (set.empty() ? std::string("flight") : set));
    }
  }
}

TEST(TalosModels, ContactModelsMatchFiniteDifferences) {
  expectContactModelsExact(Integrator::SemiImplicitEuler, "euler", 3);
}

TEST(TalosModels, Rk4ContactModelsMatchFiniteDifferences) { expectContactModelsExact(Integrator::RK4, "rk4", 5); }

// RK4's step is the classical one: halving dt divides its one-step error (against 64 RK4
// substeps) by about 2^5, the local error being O(dt^5); semi-implicit Euler's is O(dt^2), with a
// large dt^3 term here (ratio between 4 and 8).
TEST(TalosModels, Rk4StepHasFifthOrderLocalError) {
  const rt_talos::Talos t;
  std::mt19937 g(8);
  const VectorXd x = t.randomState(g, 0.1, 0.5), u = t.randomControl(g, 5.0);
  const std::string set = "feet_2x6d";
  const VectorXd ref = t.contactRef(set, x.head(t.nq()));
  auto step = [&](Integrator in, double dt, int substeps) {
    auto costs = std::make_shared<CostStack>(2 * t.nv(), t.nu());
    ContactActionModel m(t.state, t.robot, set, costs, dt / substeps, Eigen::Vector2d(0, 20), ref, in);
    auto d = m.createData(t.nu());
    VectorXd xi = x;
    for (int k = 0; k < substeps; ++k) {
      m.calc(*d, xi, u);
      xi = d->xnext;
    }
    return xi;
  };
  auto error = [&](Integrator in, double dt) {
    const VectorXd fine = step(Integrator::RK4, dt, 64), coarse = step(in, dt, 1);
    VectorXd e(2 * t.nv());
    t.state->difference(fine, coarse, e);
    return e.lpNorm<Eigen::Infinity>();
  };
  const double rk10 = error(Integrator::RK4, 0.01), rk5 = error(Integrator::RK4, 0.005);
  const double eu10 = error(Integrator::SemiImplicitEuler, 0.01), eu5 = error(Integrator::SemiImplicitEuler, 0.005);
  std::printf("one-step error at dt 10 / 5 ms: RK4 %.2e / %.2e (ratio %.1f), semi-implicit Euler %.2e / %.2e (%.1f)\n",
              rk10, rk5, rk10 / rk5, eu10, eu5, eu10 / eu5);
  EXPECT_GT(rk10 / rk5, 24.0);
  EXPECT_LT(rk10 / rk5, 40.0);
  EXPECT_GT(eu10 / eu5, 3.5);
  EXPECT_LT(eu10 / eu5, 8.0);
  EXPECT_LT(rk10, 0.02 * eu10);
}

TEST(TalosModels, ImpulseAndTerminalModelsMatchFiniteDifferences) {
  const rt_talos::Talos t;
  std::mt19937 g(4);
  for (const std::string set : {"feet_2x6d", "right_foot_6d", "left_foot_6d", "feet_2x6d_right_hand_3d"}) {
    const VectorXd x = t.randomState(g);
    ImpulseActionModel m(t.state, t.robot, set, everything(t, 0, t.randomState(g)), 0.3);
    expectExact(checkDerivatives(m, x, VectorXd()), "impulse " + set);
  }
  const VectorXd x = t.randomState(g);
  TerminalActionModel m(t.state, t.robot, everything(t, 0, t.randomState(g)));
  expectExact(checkDerivatives(m, x, VectorXd()), "terminal");
}

TEST(TalosModels, GaussNewtonHessianIsExactWhereResidualsVanish) {
  const rt_talos::Talos t;
  std::mt19937 g(6);
  const VectorXd x = t.randomState(g, 0.1, 0.3), u = t.randomControl(g);
  const int nq = t.nq(), nv = t.nv(), ndx = 2 * nv, nu = t.nu();
  // references at (x, u): every residual is zero there
  VectorXd X(12 * t.robot->nFrames()), com(3), Jcom(3 * nv);
  t.robot->frame_placements(x.data(), X.data());
  t.robot->center_of_mass(x.data(), com.data(), Jcom.data());
  const int hand = t.frame("wrist_right_ft_tool_link"), lh = t.frame("wrist_left_ft_tool_link");
  auto c = std::make_shared<CostStack>(ndx, nu);
  c->add("state", std::make_shared<ResidualState>(t.state, x), 1.0,
         Activation::weightedQuadratic(VectorXd::LinSpaced(ndx, 0.5, 2.0)));
  c->add("control", std::make_shared<ResidualControl>(u), 1e-2);
  c->add("com", std::make_shared<ResidualCoM>(com.head<3>()), 100.0);
  c->add("hand", std::make_shared<ResidualFramePlacement>(hand, X.segment<3>(12 * hand),
                                                           Eigen::Map<const Eigen::Matrix3d>(X.data() + 12 * hand + 3)), 10.0);
  c->add("left_hand", std::make_shared<ResidualFrameTranslation>(lh, X.segment<3>(12 * lh)), 3.0);
  ContactActionModel m(t.state, t.robot, "feet_2x6d", c, 0.01, Eigen::Vector2d(0, 20), t.contactRef("feet_2x6d", x.head(nq)));
  auto d = m.createData(nu), dp = m.createData(nu), dm = m.createData(nu);
  m.calc(*d, x, u);
  m.calcDiff(*d, x, u);
  EXPECT_LT(d->Lx().lpNorm<Eigen::Infinity>(), 1e-9);
  const double h = 1e-6;
  MatrixXd Nxx(ndx, ndx), Nxu(ndx, nu), Nuu(nu, nu);
  VectorXd dx(ndx), xp(x.size()), xm(x.size());
  for (int i = 0; i < ndx; ++i) {
    dx.setZero();
    dx[i] = h;
    t.state->integrate(x, dx, xp);
    dx[i] = -h;
    t.state->integrate(x, dx, xm);
    m.calc(*dp, xp, u); m.calcDiff(*dp, xp, u);
    m.calc(*dm, xm, u); m.calcDiff(*dm, xm, u);
    Nxx.col(i) = (dp->Lx() - dm->Lx()) / (2 * h);
    Nxu.row(i) = (dp->Lu() - dm->Lu()).transpose() / (2 * h);
  }
  for (int j = 0; j < nu; ++j) {
    VectorXd up = u, um = u;
    up[j] += h;
    um[j] -= h;
    m.calc(*dp, x, up); m.calcDiff(*dp, x, up);
    m.calc(*dm, x, um); m.calcDiff(*dm, x, um);
    Nuu.col(j) = (dp->Lu() - dm->Lu()) / (2 * h);
  }
  const auto rel = [](const MatrixXd& a, const MatrixXd& n) {
    return (a - n).lpNorm<Eigen::Infinity>() / std::max(1.0, n.lpNorm<Eigen::Infinity>());
  };
  const double exx = rel(d->Lxx(), Nxx), exu = rel(d->Lxu(), Nxu), euu = rel(d->Luu(), Nuu);
  std::printf("Gauss-Newton vs differences of the gradient: Lxx %.1e Lxu %.1e Luu %.1e (max |Lxx| %.3g)\n", exx, exu,
              euu, Nxx.lpNorm<Eigen::Infinity>());
  EXPECT_LT(exx, 1e-6);
  EXPECT_LT(exu, 1e-6);
  EXPECT_LT(euu, 1e-6);
  EXPECT_GT(Nxx.lpNorm<Eigen::Infinity>(), 1e-3);
}
