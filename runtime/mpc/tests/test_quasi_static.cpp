// The TALOS problem of the paper's task: quasi-static torques hold half_sitting at rest on every
// contact set (the contact dynamics give zero acceleration), the node models are of the right
// kind for their phase (tracking a plan: the held hand's force about the plan's), and their
// derivatives (dynamics and the task's cost stacks: CoM, swing foot, hand, visual, friction,
// limits) match central differences on the manifold.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>

#include "mpc/quasi_static.hpp"
#include "mpc/task_models.hpp"
#include "robots/talos/kernels.hpp"
#include "runtime/multibody/multibody_action.hpp"
#include "runtime/multibody/residuals_contact.hpp"
#include "runtime/numdiff.hpp"

namespace {

const mpc::Task& paperTask() {
  static const mpc::Task t = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
  return t;
}
const mpc::TaskModels& paperModels() {
  static const mpc::TaskModels m = mpc::buildTaskModels(paperTask());
  return m;
}

}  // namespace

TEST(QuasiStatic, HoldsHalfSittingAtRestOnEveryContactSet) {
  const auto& m = paperModels();
  const auto& robot = *m.robot;
  const Eigen::VectorXd q = m.x0.head(robot.nq), v = Eigen::VectorXd::Zero(robot.nv);
  for (const auto& set : robot.contact_sets) {
    const Eigen::VectorXd u = mpc::quasiStaticTorques(robot, &set, &robots::talos::gravity, q);
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(robot.nv), a(robot.nv), lambda(set.nc), ref(set.n_ref);
    tau.tail(robot.nu) = u;
    // At rest the Baumgarte term vanishes for kp = 0; the references do not matter then.
    ref.setZero();
    const Eigen::Vector2d gains(0.0, 10.0);
    set.dynamics(q.data(), v.data(), tau.data(), gains.data(), ref.data(), a.data(), lambda.data());
    EXPECT_LT(a.lpNorm<Eigen::Infinity>(), 1e-8) << set.name;
    // The forces carry the robot's weight (sum of the normal forces, soles level).
    double fz = 0;
    int row = 0;
    for (const auto& c : set.contacts) {
      fz += lambda[row + 2];
      row += c.dim;
    }
    if (set.name != "feet_2x6d_right_hand_3d") {  // the hand frame's z is not vertical
      // At rest (a = 0 above) the contact forces balance the weight: exactly in world axes, and
      // to 1.5e-6 of it along the sole frames' z (half_sitting's soles are level to ~2 mrad).
      EXPECT_NEAR(fz, robot.total_mass * 9.81, 1e-5 * robot.total_mass * 9.81) << set.name;
    }
  }
  // Without a contact set the torques are the joints' gravity torques.
  Eigen::VectorXd g(robot.nv);
  robots::talos::gravity(q.data(), g.data());
  EXPECT_LT((mpc::quasiStaticTorques(robot, nullptr, &robots::talos::gravity, q) - g.tail(robot.nu)).norm(), 1e-12);
}

TEST(TaskModels, NodeKindsFollowTheTimeline) {
  const auto& m = paperModels();
  ASSERT_EQ(static_cast<int>(m.running.size()), m.timeline.size());
  ASSERT_EQ(static_cast<int>(m.terminal.size()), m.timeline.size() + 1);
  for (int i = 0; i < m.timeline.size(); ++i) {
    const auto& r = m.timeline.node(i);
    if (r.impulse) {
      const auto* imp = dynamic_cast<const runtime::ImpulseActionModel*>(m.running[i].get());
      ASSERT_NE(imp, nullptr) << i;
      EXPECT_EQ(imp->contactSet()->name, r.contacts);
      EXPECT_EQ(imp->nu(), 0);
    } else {
      const auto* c = dynamic_cast<const runtime::ContactActionModel*>(m.running[i].get());
      ASSERT_NE(c, nullptr) << i;
      EXPECT_EQ(c->contactSet()->name, r.contacts);
      EXPECT_EQ(c->nu(), 32);
      EXPECT_EQ(c->integrator(), runtime::Integrator::SemiImplicitEuler);
      EXPECT_EQ(c->costs().find("swing_foot") != nullptr, r.swing) << i;
      EXPECT_EQ(c->costs().find("visual") != nullptr, r.visual) << i;
      EXPECT_EQ(c->costs().find("foot_velocity") != nullptr, r.pre_impact && r.pre_impact_contact == "left_foot");
    }
  }
}

// The task file's integrator reaches every contact node.
TEST(TaskModels, TheTasksIntegratorIsTheContactNodes) {
  mpc::Task task = paperTask();
  task.integrator = runtime::Integrator::RK4;
  const mpc::TaskModels m = mpc::buildTaskModels(task);
  int contact_nodes = 0;
  for (const auto& model : m.running)
    if (const auto* c = dynamic_cast<const runtime::ContactActionModel*>(model.get())) {
      EXPECT_EQ(c->integrator(), runtime::Integrator::RK4);
      ++contact_nodes;
    }
  EXPECT_EQ(contact_nodes, m.timeline.size() - 2);  // all but the two impact nodes
}

TEST(TaskModels, DerivativesMatchFiniteDifferences) {
  const auto& m = paperModels();
  std::mt19937 gen(7);
  std::normal_distribution<double> n01;
  // One node of each kind: double support, swing (foot SE(3)), pre-landing (foot velocity),
  // the landing impulse, reach (hand), the hand impulse, visual servo, and the terminal node.
  const auto& tl = m.timeline;
  const int reach = tl.indexAt(3.5), touch = tl.impactOf(paperTask().hand_contact_name), servo = tl.indexAt(6.0);
  ASSERT_TRUE(tl.node(200).impulse && tl.node(touch).impulse);
  ASSERT_EQ(tl.node(touch).contacts, "feet_2x6d_right_hand_3d");
  for (int i : {10, 150, 199, 200, reach, touch, servo, -1}) {
    const runtime::ActionModel& model = i < 0 ? *m.terminal.back() : *m.running[i];
    Eigen::VectorXd dx(m.state->ndx()), x(m.state->nx());
    for (int k = 0; k < dx.size(); ++k) dx[k] = 0.02 * n01(gen);
    m.state->integrate(m.x0, dx, x);
    Eigen::VectorXd u = model.nu() ? m.u_guess[std::max(i, 0)] : Eigen::VectorXd();
    for (int k = 0; k < u.size(); ++k) u[k] += 0.5 * n01(gen);
    const runtime::DerivativeErrors e = runtime::checkDerivatives(model, x, u, 1e-6);
    std::printf("node %4d (%s): max relative error %.2e\n", i, i < 0 ? "terminal" : tl.node(i).contacts.c_str(),
                e.max());
    EXPECT_LT(e.max(), 1e-6) << "node " << i << ": Fx " << e.Fx << " Fu " << e.Fu << " Lx " << e.Lx << " Lu "
                             << e.Lu;
  }
}

TEST(TaskModels, TrackingKeepsTheHandForceNearThePlans) {
  // A stand-in plan: the start state and the quasi-static torques at every node.
  const auto& m = paperModels();
  mpc::TaskModelOptions opt;
  for (int i = 0; i < m.timeline.size(); ++i) {
    opt.reference.xs.push_back(m.x0);
    opt.reference.us.push_back(m.u_guess[i]);
  }
  opt.reference.xs.push_back(m.x0);
  const mpc::TaskModels tracking = mpc::buildTaskModels(paperTask(), opt);
  ASSERT_GT(paperTask().weights.hand_force, 0);
  int checked = 0;
  for (int i = 0; i < m.timeline.size(); ++i) {
    const auto& r = m.timeline.node(i);
    if (r.impulse) continue;
    const auto& own = dynamic_cast<const runtime::ContactActionModel&>(*m.running[i]);
    EXPECT_EQ(own.costs().find("hand_force"), nullptr) << "the offline plan's node " << i;
    const auto& model = dynamic_cast<const runtime::ContactActionModel&>(*tracking.running[i]);
    const bool held = r.hand_on_table;
    ASSERT_EQ(model.costs().find("hand_force") != nullptr, held) << i;
    if (!held || i % 50) continue;
    // Zero at the plan's state and torques, not elsewhere.
    const auto& res = dynamic_cast<const runtime::ResidualContactForce&>(*model.costs().find("hand_force")->residual);
    auto d = model.createData(model.nu());
    Eigen::Vector3d f;
    model.calc(*d, opt.reference.xs[i], opt.reference.us[i]);
    res.calc(static_cast<runtime::MultibodyActionData&>(*d).mb, opt.reference.xs[i], opt.reference.us[i], f);
    EXPECT_LT(f.norm(), 1e-9) << i;
    Eigen::VectorXd u = opt.reference.us[i];
    u[22] += 5.0;  // the right shoulder
    model.calc(*d, opt.reference.xs[i], u);
    res.calc(static_cast<runtime::MultibodyActionData&>(*d).mb, opt.reference.xs[i], u, f);
    EXPECT_GT(f.norm(), 1.0) << i;
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

// Along the ramp the targets move too, from the re-solved plan's to the task's.
TEST(TaskModels, AReSolveRampsTheVisualWeightAndTargetsInAndHoldsTheHandForceMeanwhile) {
  const auto& m = paperModels();
  const mpc::Task& task = paperTask();
  const int i_impact = m.timeline.impactOf(task.hand_contact_name);
  ASSERT_GT(i_impact, 0);
  mpc::TaskModelOptions opt;
  opt.resolve_from_s = m.timeline.node(i_impact + 50).t;
  opt.visual_ramp_s = 1.0;
  opt.targets_moved_by = Eigen::Vector3d(-0.1, 0.02, 0);
  for (int i = 0; i < m.timeline.size(); ++i) {  // a stand-in plan, as above
    opt.resolved_plan.xs.push_back(m.x0);
    opt.resolved_plan.us.push_back(m.u_guess[i]);
  }
  opt.resolved_plan.xs.push_back(m.x0);
  const mpc::TaskModels re = mpc::buildTaskModels(task, opt);
  int ramped = 0;
  for (int i = i_impact + 1; i < m.timeline.size(); ++i) {
    const auto& model = dynamic_cast<const runtime::ContactActionModel&>(*re.running[i]);
    const double s = (m.timeline.node(i).t - opt.resolve_from_s) / opt.visual_ramp_s;
    const double ramp = s < 0 ? 1.0 : mpc::smoothStep(s);
    ASSERT_NE(model.costs().find("visual"), nullptr) << i;
    EXPECT_NEAR(model.costs().find("visual")->weight, ramp * task.weights.visual, 1e-12) << i;
    const auto& visual = dynamic_cast<const runtime::ResidualVisualPoints&>(*model.costs().find("visual")->residual);
    const Eigen::Matrix3Xd want = re.visual->points().colwise() - (1.0 - ramp) * opt.targets_moved_by;
    EXPECT_LT((visual.points() - want).norm(), 1e-12) << i;
    EXPECT_EQ(&visual == re.visual.get(), ramp >= 1.0) << "node " << i << ": the shared residual past the ramp";
    const runtime::Cost* hold = model.costs().find("hand_force");
    if (s < 0 || s >= 1) {
      EXPECT_EQ(hold, nullptr) << "node " << i << ": not re-solved, or past the ramp";
      continue;
    }
    ASSERT_NE(hold, nullptr) << i;
    EXPECT_NEAR(hold->weight, (1 - ramp) * task.weights.hand_force, 1e-15) << i;
    // About the re-solved plan's force: zero at its state and torques.
    const auto& res = dynamic_cast<const runtime::ResidualContactForce&>(*hold->residual);
    auto d = model.createData(model.nu());
    Eigen::Vector3d f;
    model.calc(*d, opt.resolved_plan.xs[i], opt.resolved_plan.us[i]);
    res.calc(static_cast<runtime::MultibodyActionData&>(*d).mb, opt.resolved_plan.xs[i], opt.resolved_plan.us[i], f);
    EXPECT_LT(f.norm(), 1e-9) << i;
    ++ramped;
  }
  EXPECT_GT(ramped, 90);  // the ramp's second of nodes
}

// The gripper's turn is held with the on-table weight while it rests on the table (set apart
// here), with the reach's over the reach's last 0.3 s, and not at all before.
TEST(TaskModels, TheGrippersTurnIsHeldOnTheTableAndOverTheReachsEnd) {
  mpc::Task task = paperTask();
  task.weights.hand_angular_velocity_on_table = 10.0 * task.weights.hand_angular_velocity;
  const mpc::TaskModels m = mpc::buildTaskModels(task);
  const mpc::WeightSpec& w = task.weights;
  const int i_impact = m.timeline.impactOf(task.hand_contact_name);
  ASSERT_GT(i_impact, 0);
  const double t_impact = m.timeline.node(i_impact).t;
  int on_table = 0, settling = 0;
  for (int i = 0; i < m.timeline.size(); ++i) {
    const auto& r = m.timeline.node(i);
    if (r.impulse) continue;
    const auto& model = dynamic_cast<const runtime::ContactActionModel&>(*m.running[i]);
    const runtime::Cost* turn = model.costs().find("hand_angular_velocity");
    if (r.hand_on_table) {
      ASSERT_NE(turn, nullptr) << i;
      EXPECT_DOUBLE_EQ(turn->weight, w.hand_angular_velocity_on_table) << i;
      ++on_table;
    } else if (r.t < t_impact && r.t > t_impact - 0.3 + 1e-9) {
      ASSERT_NE(turn, nullptr) << i;
      EXPECT_DOUBLE_EQ(turn->weight, w.hand_angular_velocity) << i;
      ++settling;
    } else if (r.t < t_impact - 0.3 - 1e-9) {
      EXPECT_EQ(turn, nullptr) << i;
    }
  }
  EXPECT_GT(on_table, 300);
  EXPECT_GE(settling, 29);
}

// The reaching arm's joints are held over the reach's last 0.3 s and the first 0.1 s on the table,
// and only they: the cost's weights select hand_contact.arm_joints.
TEST(TaskModels, TheArmsJointsAreHeldAboutTheTouchDown) {
  const mpc::Task& task = paperTask();
  const mpc::TaskModels& m = paperModels();
  ASSERT_GT(task.weights.arm_touchdown_velocity, 0);
  const int i_impact = m.timeline.impactOf(task.hand_contact_name);
  ASSERT_GT(i_impact, 0);
  const double t_impact = m.timeline.node(i_impact).t;
  int held = 0;
  for (int i = 0; i < m.timeline.size(); ++i) {
    const auto& r = m.timeline.node(i);
    if (r.impulse) continue;
    const auto& model = dynamic_cast<const runtime::ContactActionModel&>(*m.running[i]);
    const runtime::Cost* arm = model.costs().find("arm_touchdown_velocity");
    const bool inside = r.t > t_impact - 0.3 + 1e-9 && r.t < t_impact + 0.1 - 1e-9;
    const bool outside = r.t < t_impact - 0.3 - 1e-9 || r.t > t_impact + 0.1 + 1e-9;
    if (!inside) {
      if (outside) {
        EXPECT_EQ(arm, nullptr) << i;
      }
      continue;
    }
    ASSERT_NE(arm, nullptr) << i;
    EXPECT_DOUBLE_EQ(arm->weight, task.weights.arm_touchdown_velocity) << i;
    for (int j = 0; j < m.robot->nu; ++j) {
      const std::string& joint = m.robot->joint_names[j];
      const bool of_the_arm = std::count(task.hand_arm_joints.begin(), task.hand_arm_joints.end(), joint) > 0;
      EXPECT_EQ(arm->activation.weights()[j], of_the_arm ? 1.0 : 0.0) << joint;
    }
    ++held;
  }
  EXPECT_GE(held, 38);  // 29 reaching nodes and 10 on the table, less the boundaries'
}

// Names the loader cannot check without the robot: the builder's errors name the file and the field.
TEST(TaskModels, NamesUnknownToTheRobotAreErrorsOfTheirField) {
  const auto errorOf = [](const mpc::Task& t) {
    try {
      mpc::buildTaskModels(t);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  mpc::Task support_swings = paperTask();
  ASSERT_EQ(support_swings.phases[1].contacts, "right_foot_6d");
  support_swings.phases[1].swing.contact = "right_foot";
  EXPECT_NE(errorOf(support_swings).find("phases[1].swing.contact: 'right_foot' supports the robot"), std::string::npos)
      << errorOf(support_swings);
  mpc::Task no_such_hand = paperTask();
  no_such_hand.hand_contact_name = "left_hand";
  EXPECT_NE(errorOf(no_such_hand).find("hand_contact.contact: no contact named 'left_hand'"), std::string::npos)
      << errorOf(no_such_hand);
  mpc::Task no_such_joint = paperTask();
  no_such_joint.hand_arm_joints[2] = "arm_right_3";
  EXPECT_NE(errorOf(no_such_joint).find("hand_contact.arm_joints[2]: 'arm_right_3' is not an actuated joint"),
            std::string::npos)
      << errorOf(no_such_joint);
  mpc::Task no_such_set = paperTask();
  no_such_set.phases[0].contacts = "feet_2x3d";
  EXPECT_NE(errorOf(no_such_set).find("phases[0].contacts: 'feet_2x3d' is not a contact set"), std::string::npos);
  EXPECT_NE(errorOf(no_such_set).find("paper.yaml"), std::string::npos);
}
