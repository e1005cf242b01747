#pragma once
// The benchmark problem (and the allocation test's): TALOS in double support (both feet 6D),
// T nodes of dt, reaching with the right hand (SE(3) placement) while tracking the CoM of
// half_sitting, with posture and control regularisation, from half_sitting; warm start at the
// quasi-static torques (a = 0 at x0).
#include "runtime/problem.hpp"
#include "talos_fixture.hpp"

namespace rt_talos {

inline std::shared_ptr<CostStack> reachCosts(const Talos& t, bool terminal) {
  const int nv = t.nv(), nu = terminal ? 0 : t.nu();
  auto c = std::make_shared<CostStack>(2 * nv, nu);
  VectorXd com(3), J(3 * nv);
  t.robot->center_of_mass(t.q0.data(), com.data(), J.data());
  // posture weights: base position free, base orientation stiff, joints light, velocities moderate
  VectorXd w(2 * nv);
  w << VectorXd::Zero(3), VectorXd::Constant(3, 500.0), VectorXd::Constant(nv - 6, 0.01), VectorXd::Constant(nv, 10.0);
  c->add("com", std::make_shared<ResidualCoM>(com.head<3>()), terminal ? 1e3 : 1e2);
  c->add("hand", std::make_shared<ResidualFramePlacement>(t.frame("wrist_right_ft_tool_link"), Eigen::Vector3d(0.4, -0.3, 1.0),
                                                           Eigen::Matrix3d::Identity()),
         terminal ? 1e3 : 1e1);
  c->add("posture", std::make_shared<ResidualState>(t.state, t.x0()), terminal ? 1e1 : 1e-1, Activation::weightedQuadratic(w));
  if (!terminal) c->add("control", std::make_shared<ResidualControl>(VectorXd::Zero(nu)), 1e-3);
  return c;
}

/// u with a(x, u) = 0 in least squares (exact if reachable): a is affine in tau.
inline VectorXd quasiStatic(const Talos& t, const ContactActionModel& m, const VectorXd& x) {
  auto d = m.createData(m.nu());
  const VectorXd u0 = VectorXd::Zero(m.nu());
  m.calc(*d, x, u0);
  m.calcDiff(*d, x, u0);
  const auto& mb = static_cast<MultibodyActionData&>(*d).mb;
  const MatrixXd B = ConstMatMap(mb.da_dtau.data(), t.nv(), t.nv()).rightCols(t.nu());
  return -B.completeOrthogonalDecomposition().solve(mb.a);
}

struct ReachProblem {
  std::shared_ptr<ShootingProblem> problem;
  std::shared_ptr<ContactActionModel> running;
  std::shared_ptr<TerminalActionModel> terminal;
  VectorXd x0, u0;
};

inline ReachProblem makeReachProblem(const Talos& t, int T, double dt, bool torque_limits = false,
                                     Integrator integrator = Integrator::SemiImplicitEuler) {
  ReachProblem p;
  p.x0 = t.x0();
  p.running = std::make_shared<ContactActionModel>(t.state, t.robot, "feet_2x6d", reachCosts(t, false), dt,
                                                   Eigen::Vector2d(0, 50), t.contactRef("feet_2x6d", t.q0), integrator);
  if (torque_limits) p.running->setTorqueLimits();
  p.terminal = std::make_shared<TerminalActionModel>(t.state, t.robot, reachCosts(t, true));
  p.problem = std::make_shared<ShootingProblem>(p.x0, std::vector<std::shared_ptr<const ActionModel>>(T, p.running),
                                                p.terminal);
  p.u0 = quasiStatic(t, *p.running, p.x0);
  return p;
}

}  // namespace rt_talos
