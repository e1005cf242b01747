#include "mpc/task_models.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "mpc/quasi_static.hpp"
#include "robots/talos/kernels.hpp"
#include "runtime/multibody/activation.hpp"
#include "runtime/multibody/cost_stack.hpp"
#include "runtime/multibody/multibody_action.hpp"
#include "runtime/multibody/residuals_contact.hpp"
#include "runtime/multibody/residuals_frame.hpp"
#include "runtime/multibody/residuals_state.hpp"
#include "runtime/talos/talos_binding.hpp"

namespace mpc {
namespace {

using runtime::Activation;
using runtime::CostStack;
using Eigen::VectorXd;

// The soft torque barrier starts this fraction of the URDF effort limits in, so that its optimum
// lies inside box-FDDP's hard box. At the limits themselves the offline plan's FDDP stage ended
// 0.3 % over them; clamping that opened gaps whose closing step the box stage's line search
// rejected at every step length for 8 iterations (13 box iterations that changed the cost by
// less than 1e-3).
constexpr double kTorqueBarrierFraction = 0.995;

// The hand_angular_velocity cost holds the gripper's turn on the table and over the reach's last
// kHandSettleTime; the hand_load_ramp cost holds its force down over kHandLoadRampTime from the
// touch-down, its weight falling as (1 - t / ramp)^2.
constexpr double kHandSettleTime = 0.3;    // s
constexpr double kHandLoadRampTime = 0.3;  // s
// The arm_touchdown_velocity cost holds the reaching arm's joints over kHandSettleTime before the
// touch-down and kArmSettleOnTableTime after it.
constexpr double kArmSettleOnTableTime = 0.1;  // s

// Per-coordinate weights of the posture residual x (-) x_ref (ndx = 2 nv).
VectorXd postureWeights(const runtime::RobotBinding& robot, const WeightSpec& w) {
  const int nv = robot.nv, nb = robot.nb();
  VectorXd s(2 * nv);
  s.head(nb).setConstant(w.posture_base);
  for (int j = 0; j < robot.nu; ++j) {
    const std::string& n = robot.joint_names[j];
    double wj = w.posture_arms;
    if (n.rfind("leg_", 0) == 0) wj = w.posture_legs;
    else if (n.rfind("torso_", 0) == 0) wj = w.posture_torso;
    else if (n.rfind("head_", 0) == 0) wj = w.posture_head;
    s[nb + j] = wj;
  }
  s.tail(nv).setConstant(w.velocity);
  return s;
}

// Contact references of a set at a node: 6D feet [p, R col-major], 3D hand [p].
VectorXd contactReference(const runtime::ContactSetBinding& set, const NodeRef& r, const Task& task) {
  VectorXd ref(set.n_ref);
  int o = 0;
  for (const auto& c : set.contacts) {
    if (c.dim == 6) {
      const Placement& pl = c.name == "left_foot" ? r.left_foot : r.right_foot;
      ref.segment<3>(o) = pl.p;
      ref.segment<9>(o + 3) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(pl.R.data());
      o += 12;
    } else {
      if (c.name != task.hand_contact_name)
        throw std::runtime_error(fmt::format("{}: contact '{}' of set '{}' has no reference in the task",
                                             task.file.string(), c.name, set.name));
      ref.segment<3>(o) = r.hand_contact;
      o += 3;
    }
  }
  return ref;
}

// The hand's contact force of a contact set's dynamics at (x, u).
Eigen::Vector3d handForce(const runtime::RobotBinding& robot, const runtime::ContactSetBinding& set, int hand_frame,
                          const Eigen::Vector2d& gains, const VectorXd& contact_ref, const VectorXd& x,
                          const VectorXd& u) {
  VectorXd tau = VectorXd::Zero(robot.nv), a(robot.nv), lambda(set.nc);
  tau.tail(robot.nu) = u;
  set.dynamics(x.data(), x.data() + robot.nq, tau.data(), gains.data(), contact_ref.data(), a.data(), lambda.data());
  int row = 0;
  for (const auto& c : set.contacts) {
    if (c.frame == hand_frame) return lambda.segment<3>(row);
    row += c.dim;
  }
  throw std::logic_error("handForce: the contact set has no hand contact");
}

struct Builder {
  const Task& task;
  const TaskModelOptions& opt;
  TaskModels& m;
  VectorXd posture_w;
  VectorXd arm_joints;  // (nu) 1 on hand_contact.arm_joints, 0 elsewhere

  // field: where the task names the contact, for the error.
  int frameOf(const std::string& contact, const std::string& field) const {
    for (const auto& s : m.robot->contact_sets)
      for (const auto& c : s.contacts)
        if (c.name == contact) return c.frame;
    throw std::runtime_error(fmt::format("{}: {}: no contact named '{}' in the robot's contact sets",
                                         task.file.string(), field, contact));
  }

  // The visual weight's factor at time t in a re-solve (TaskModelOptions::resolve_from_s).
  double visualRamp(double t) const {
    if (opt.resolve_from_s < 0 || t < opt.resolve_from_s) return 1.0;  // not re-solved there
    return smoothStep((t - opt.resolve_from_s) / opt.visual_ramp_s);
  }

  // The shared visual residual, or along a re-solve's ramp one whose targets lie between the
  // resolved plan's and the task's.
  std::shared_ptr<runtime::ResidualVisualPoints> visualResidual(double t) const {
    const double ramp = visualRamp(t);
    if (ramp >= 1.0 || opt.targets_moved_by.isZero()) return m.visual;
    const Eigen::Matrix3Xd P = m.visual->points().colwise() - (1.0 - ramp) * opt.targets_moved_by;
    auto between = std::make_shared<runtime::ResidualVisualPoints>(*m.visual);
    between->setPoints(P);
    return between;
  }

  void addStateCosts(CostStack& c, const NodeRef& r, double scale, const VectorXd& x_ref) const {
    const WeightSpec& w = task.weights;
    c.add("com", std::make_shared<runtime::ResidualCoM>(r.com), scale * w.com);
    c.add("posture", std::make_shared<runtime::ResidualState>(m.state, x_ref), scale,
          Activation::weightedQuadratic(posture_w));
    const int nu = m.robot->nu;
    c.add("joint_limits", std::make_shared<runtime::ResidualJointPosition>(*m.robot), scale * w.joint_limits,
          Activation::barrier(m.robot->joint_lower, m.robot->joint_upper, VectorXd::Ones(nu)));
    // The reach weight grows geometrically from the hold weight to the reach weight over the
    // phase: a receding window whose tail enters the reach meets a small weight first, not the
    // full one on a reference its warm start never saw.
    if (r.hand_track || r.hand_hold) {
      const double wh = r.hand_track && w.hand_hold > 0 ? w.hand_hold * std::pow(w.hand / w.hand_hold, r.hand_progress)
                        : r.hand_track                  ? w.hand
                                                        : w.hand_hold;
      c.add("hand", std::make_shared<runtime::ResidualFrameTranslation>(m.hand_frame, r.hand_ref), scale * wh);
    }
    // Tracking a plan, where the reach is over the table, the hand stays above its top: a window
    // planned before the touch-down would otherwise carry the descent on through the table, and
    // its policy would press the hand into it until a replan knows of the contact. Not offline:
    // from the initial guess (the hand at its start, under the top's height) it led the solver to
    // another minimum (cost 508.6 against 404.3).
    if (r.hand_track && w.hand_above_table > 0 && !opt.reference.xs.empty() && task.table.covers(r.hand_ref.head<2>())) {
      const double inf = std::numeric_limits<double>::infinity();
      c.add("hand_above_table", std::make_shared<runtime::ResidualFrameTranslation>(m.hand_frame, Eigen::Vector3d::Zero()),
            scale * w.hand_above_table,
            Activation::barrier(Eigen::Vector3d(-inf, -inf, task.table.top_height), Eigen::Vector3d::Constant(inf)));
    }
    // The discrete contact model (acceleration-level constraint, kp = 0) lets a point contact
    // drift when the body turns fast about it; the offline plan must not use that. Not when
    // tracking a plan: there the contact is where the measured hand touched down.
    if (r.hand_on_table && w.hand_contact > 0 && opt.reference.xs.empty())
      c.add("hand_contact", std::make_shared<runtime::ResidualFrameTranslation>(m.hand_frame, task.hand_contact_W),
            scale * w.hand_contact);
    if (r.hand_upright && w.hand_orientation > 0)
      c.add("hand_orientation",
            std::make_shared<runtime::ResidualFrameAxis>(m.hand_frame, task.hand_up_axis, Eigen::Vector3d::UnitZ()),
            scale * w.hand_orientation);
    if (r.swing) {
      const int f = frameOf(r.swing_contact, "swing.contact");
      c.add("swing_foot", std::make_shared<runtime::ResidualFramePlacement>(f, r.swing_ref.p, r.swing_ref.R),
            scale * w.foot);
    }
    if (r.visual) c.add("visual", visualResidual(r.t), scale * w.visual * visualRamp(r.t));
  }

  std::shared_ptr<const runtime::ActionModel> running(int i, const NodeRef& r, const VectorXd& x_ref,
                                                      const VectorXd& u_ref) const {
    const WeightSpec& w = task.weights;
    const runtime::ContactSetBinding* set = m.robot->contactSet(r.contacts);
    auto costs = std::make_shared<CostStack>(m.state->ndx(), m.robot->nu);
    addStateCosts(*costs, r, 1.0, x_ref);
    costs->add("control", std::make_shared<runtime::ResidualControl>(u_ref), w.control);
    costs->add("torque_limits", std::make_shared<runtime::ResidualControl>(VectorXd::Zero(m.robot->nu)),
               w.torque_limits,
               Activation::barrier(-kTorqueBarrierFraction * m.robot->effort_limit,
                                   kTorqueBarrierFraction * m.robot->effort_limit));
    const double inf = std::numeric_limits<double>::infinity();
    for (const auto& c : set->contacts) {
      // The cone is about the contact frame's z: the soles', and the hand's once the
      // hand_orientation cost keeps its up axis along the table normal.
      if (c.dim != 6 && !(w.hand_orientation > 0 && task.hand_up_axis.isApprox(Eigen::Vector3d::UnitZ()))) continue;
      costs->add("friction_" + c.name, std::make_shared<runtime::ResidualFrictionCone>(c.frame, task.friction_mu),
                 w.friction, Activation::barrier(VectorXd::Constant(5, -inf), VectorXd::Zero(5)));
      if (c.dim != 6) continue;
      costs->add("cop_" + c.name,
                 std::make_shared<runtime::ResidualCenterOfPressure>(c.frame, task.foot_support.x(), task.foot_support.y()),
                 w.center_of_pressure, Activation::barrier(VectorXd::Constant(4, -inf), VectorXd::Zero(4)));
      if (w.yaw_moment > 0)
        costs->add("yaw_" + c.name,
                   std::make_shared<runtime::ResidualYawMoment>(c.frame, task.foot_support.x(), task.foot_support.y(),
                                                                task.friction_mu),
                   w.yaw_moment, Activation::barrier(VectorXd::Constant(8, -inf), VectorXd::Zero(8)));
    }
    if (r.pre_impact && r.pre_impact_contact != task.hand_contact_name)
      costs->add("foot_velocity",
                 std::make_shared<runtime::ResidualFrameVelocity>(*m.robot, frameOf(r.pre_impact_contact, "swing.contact"),
                                                                  Eigen::Matrix<double, 6, 1>::Zero()),
                 w.foot_impact_velocity);
    // The plan's point contact leaves the gripper free to turn about its tip; the simulator's
    // gripper, a box, pivots on a corner instead and carries the tip along the table.
    const bool hand_settling =
        r.hand_track && (1.0 - r.hand_progress) * task.phases[r.phase].duration < kHandSettleTime;
    const double turn_weight =
        r.hand_on_table ? w.hand_angular_velocity_on_table : hand_settling ? w.hand_angular_velocity : 0.0;
    if (turn_weight > 0)
      costs->add("hand_angular_velocity",
                 std::make_shared<runtime::ResidualFrameVelocity>(*m.robot, m.hand_frame,
                                                                  Eigen::Matrix<double, 6, 1>::Zero()),
                 turn_weight, Activation::weightedQuadratic((VectorXd(6) << 0, 0, 0, 1, 1, 1).finished()));
    // The plan otherwise touches down with the shoulder and the wrist turning at 1.3 rad/s about
    // the resting tip; the first policy that knew of the contact stopped them on the table and
    // lifted the simulator's gripper off it (docs/journal/sim.md, thirtieth session).
    const bool after_reach = r.hand_on_table && r.phase > 0 && task.phases[r.phase - 1].hand_reach;
    const double since_touch = r.t - m.timeline.phaseStarts()[r.phase];
    if (w.arm_touchdown_velocity > 0 && (hand_settling || (after_reach && since_touch < kArmSettleOnTableTime)))
      costs->add("arm_touchdown_velocity", std::make_shared<runtime::ResidualJointVelocity>(*m.robot),
                 w.arm_touchdown_velocity, Activation::weightedQuadratic(arm_joints));
    const Eigen::Vector2d gains(task.baumgarte_kp, task.baumgarte_kd);
    const VectorXd contact_ref = contactReference(*set, r, task);
    // Tracking a plan, the hand's force is kept near the plan's: the three-contact gains then
    // hold the posture with the feet, not by pulling or pushing on a table the hand only rests on.
    // Re-solving a plan, near the force of the plan being re-solved while the visual weight ramps
    // in, the weight falling as that rises.
    const bool tracking = !opt.reference.xs.empty();
    const bool resolving = opt.resolve_from_s >= 0 && r.t >= opt.resolve_from_s && !opt.resolved_plan.xs.empty();
    const double hold = tracking ? 1.0 : resolving ? 1.0 - visualRamp(r.t) : 0.0;
    if (r.hand_on_table && w.hand_force > 0 && hold > 0) {
      const TrajectoryReference& held = tracking ? opt.reference : opt.resolved_plan;
      const Eigen::Vector3d f =
          handForce(*m.robot, *set, m.hand_frame, gains, contact_ref, held.xs[i], tracking ? u_ref : held.us[i]);
      costs->add("hand_force", std::make_shared<runtime::ResidualContactForce>(m.hand_frame, f), w.hand_force * hold);
    }
    // Offline, the hand takes its load gradually: the first replan that knows of the touch-down
    // restarts its window from the plan, and a plan loading the hand at once (120 N) has the
    // policy press it down in one step. Tracking, hand_force then follows the ramped force.
    if (after_reach && since_touch < kHandLoadRampTime && w.hand_load_ramp > 0 && opt.reference.xs.empty()) {
      const double fall = 1.0 - since_touch / kHandLoadRampTime;
      costs->add("hand_load_ramp", std::make_shared<runtime::ResidualContactForce>(m.hand_frame),
                 w.hand_load_ramp * fall * fall);
    }
    auto model = std::make_shared<runtime::ContactActionModel>(m.state, m.robot, r.contacts, costs, task.dt, gains,
                                                               contact_ref, task.integrator);
    if (opt.torque_limits) model->setTorqueLimits(1.0);
    return model;
  }

  std::shared_ptr<const runtime::ActionModel> impulse(const NodeRef& r, const VectorXd& x_ref) const {
    auto costs = std::make_shared<CostStack>(m.state->ndx(), 0);
    NodeRef plain = r;
    plain.visual = false;
    addStateCosts(*costs, plain, task.dt, x_ref);
    if (r.impact_contact == task.hand_contact_name)
      costs->add("hand_impulse", std::make_shared<runtime::ResidualContactForce>(m.hand_frame), task.weights.hand_impact);
    return std::make_shared<runtime::ImpulseActionModel>(m.state, m.robot, r.contacts, costs);
  }

  std::shared_ptr<const runtime::ActionModel> terminal(const NodeRef& r, const VectorXd& x_ref) const {
    auto costs = std::make_shared<CostStack>(m.state->ndx(), 0);
    NodeRef plain = r;
    plain.swing = false;  // the state costs that make sense on a final state
    addStateCosts(*costs, plain, task.weights.terminal, x_ref);
    return std::make_shared<runtime::TerminalActionModel>(m.state, m.robot, costs);
  }
};

}  // namespace

StartKinematics startKinematics(const runtime::RobotBinding& robot, const Eigen::VectorXd& q, int left_foot,
                                int right_foot, int hand) {
  VectorXd P(12 * robot.nFrames());
  robot.frame_placements(q.data(), P.data());
  Eigen::MatrixXd Jcom(3, robot.nv);
  StartKinematics s;
  robot.center_of_mass(q.data(), s.com.data(), Jcom.data());
  auto placement = [&](int f) {
    Placement p;
    p.p = P.segment<3>(12 * f);
    p.R = Eigen::Map<const Eigen::Matrix3d>(P.data() + 12 * f + 3);
    return p;
  };
  s.left_foot = placement(left_foot);
  s.right_foot = placement(right_foot);
  s.hand = P.segment<3>(12 * hand);
  return s;
}

TaskModels buildTaskModels(const Task& task, const TaskModelOptions& options) {
  TaskModels m;
  m.robot = options.robot ? options.robot : runtime::talos::makeBinding();
  m.state = runtime::talos::makeState();
  const auto& robot = *m.robot;
  const std::string file = task.file.string();
  for (std::size_t i = 0; i < task.phases.size(); ++i) {
    const PhaseSpec& ph = task.phases[i];
    const runtime::ContactSetBinding* set = robot.contactSet(ph.contacts);
    if (!set)
      throw std::runtime_error(
          fmt::format("{}: phases[{}].contacts: '{}' is not a contact set of {}", file, i, ph.contacts, robot.name));
    if (ph.swing.set)
      for (const auto& c : set->contacts)
        if (c.name == ph.swing.contact)
          throw std::runtime_error(fmt::format("{}: phases[{}].swing.contact: '{}' supports the robot in the phase's "
                                               "contact set '{}'", file, i, ph.swing.contact, ph.contacts));
  }
  m.camera_frame = robot.frameIndex(task.camera.frame);
  if (m.camera_frame < 0)
    throw std::runtime_error(fmt::format("{}: camera.frame: '{}' is not an operational frame", file, task.camera.frame));

  const double tracking = options.reference.xs.empty() ? 1.0 : task.weights.plan_tracking;
  Builder b{task, options, m, tracking * postureWeights(robot, task.weights), VectorXd::Zero(robot.nu)};
  for (std::size_t k = 0; k < task.hand_arm_joints.size(); ++k) {
    const int j = robot.jointIndex(task.hand_arm_joints[k]);
    if (j < 0)
      throw std::runtime_error(fmt::format("{}: hand_contact.arm_joints[{}]: '{}' is not an actuated joint of {}", file,
                                           k, task.hand_arm_joints[k], robot.name));
    b.arm_joints[j] = 1;
  }
  m.hand_frame = b.frameOf(task.hand_contact_name, "hand_contact.contact");
  m.left_foot_frame = b.frameOf("left_foot", "the feet (left_foot, right_foot)");
  m.right_foot_frame = b.frameOf("right_foot", "the feet (left_foot, right_foot)");

  const VectorXd q0 = runtime::talos::halfSitting(task.srdf.string());
  if (task.posture != "half_sitting") {
    // halfSitting places the base on the ground; other postures would need the same levelling.
    throw std::runtime_error(fmt::format("{}: robot.posture: only half_sitting is supported", file));
  }
  m.x0 = VectorXd::Zero(m.state->nx());
  m.x0.head(robot.nq) = q0;
  m.start = startKinematics(robot, q0, m.left_foot_frame, m.right_foot_frame, m.hand_frame);
  m.timeline = Timeline(task, m.start);

  Eigen::Matrix3Xd P(3, 4);
  VectorXd s_star(8);
  for (int i = 0; i < 4; ++i) {
    P.col(i) = task.visual.points_W[i];
    s_star.segment<2>(2 * i) = task.visual.desired_px[i];
  }
  runtime::PinholeCamera cam;
  cam.width = task.camera.width;
  cam.height = task.camera.height;
  cam.fx = task.camera.fx;
  cam.fy = task.camera.fy;
  cam.cx = task.camera.cx;
  cam.cy = task.camera.cy;
  m.visual = std::make_shared<runtime::ResidualVisualPoints>(m.camera_frame, P, s_star, cam, true);

  const int N = m.timeline.size();
  const TrajectoryReference& ref = options.reference;
  if (!ref.xs.empty() && (static_cast<int>(ref.xs.size()) != N + 1 || static_cast<int>(ref.us.size()) != N))
    throw std::invalid_argument(fmt::format("buildTaskModels: the reference has {} states and {} controls, the timeline "
                                            "{} nodes", ref.xs.size(), ref.us.size(), N));
  auto x_ref = [&](int i) -> const VectorXd& { return ref.xs.empty() ? m.x0 : ref.xs[i]; };
  m.running.reserve(N);
  m.terminal.reserve(N + 1);
  m.u_guess.reserve(N);
  for (int i = 0; i < N; ++i) {
    const NodeRef& r = m.timeline.node(i);
    if (r.impulse) {
      m.running.push_back(b.impulse(r, x_ref(i)));
      m.u_guess.emplace_back();
    } else {
      m.u_guess.push_back(quasiStaticTorques(robot, robot.contactSet(r.contacts), &robots::talos::gravity, q0));
      m.running.push_back(b.running(i, r, x_ref(i), ref.us.empty() ? m.u_guess.back() : ref.us[i]));
    }
    m.terminal.push_back(b.terminal(r.impulse && i + 1 < N ? m.timeline.node(i + 1) : r, x_ref(i)));
  }
  m.terminal.push_back(b.terminal(m.timeline.terminal(), x_ref(N)));
  return m;
}

}  // namespace mpc
