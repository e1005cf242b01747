#pragma once
// The TALOS problem of a task: one action model per timeline node (contact phase or impact) and a
// terminal model per node (the receding horizon ends anywhere on the timeline), each with its own
// cost stack holding that node's references. Built once at set-up; the offline solve binds node i
// to running(i), the receding-horizon controller binds its node k to running(i0 + k).
//
// Costs of a running node (the model weights them by dt):
//   com           CoM - timeline reference                                 weights.com
//   posture       x (-) x_ref, per-group weights (base, legs, torso, arms, head; velocities);
//                 x_ref the start state, or the reference trajectory's state
//   control       u - quasi-static torques of the set, or the reference's   weights.control
//   torque_limits barrier outside 99.5 % of the URDF effort limits           weights.torque_limits
//   joint_limits  barrier outside the URDF position limits                   weights.joint_limits
//   friction_*    linearised friction cone of each foot in the set, and of
//                 the hand when its up axis is held along the table normal   weights.friction
//   swing_foot    SE(3) of the swing foot (single support)                   weights.foot
//   foot_velocity zero swing-foot velocity, node before landing              weights.foot_impact_velocity
//   hand          hand position: reach reference / hold at start             weights.hand / hand_hold
//   hand_above_table  the hand's point not below the table top over it       weights.hand_above_table
//   hand_contact  hand contact point at the table point, after the reach      weights.hand_contact
//   hand_force    the held hand's force about the tracked plan's, or about the
//                 re-solved plan's while the visual weight ramps in          weights.hand_force
//   hand_load_ramp  offline: the hand's force, falling over 0.3 s from touch-down  weights.hand_load_ramp
//   hand_orientation  hand's up axis along the table normal, from the reach on  weights.hand_orientation
//   hand_angular_velocity  the gripper not turning, over the reach's end and on
//                 the table                                                  weights.hand_angular_velocity(_on_table)
//   cop_*         feet's centre of pressure inside foot_support              weights.center_of_pressure
//   yaw_*         feet's yaw moment within what friction_mu holds on
//                 foot_support                                               weights.yaw_moment
//   visual        image error of the four points (pixels), shared residual   weights.visual
//                 (a re-solve's ramp: one per node, its targets on the way to the task's)
// Impact nodes carry posture, CoM and limits (weights times dt) and, for the hand's impact, its
// impulse (weights.hand_impact); terminal nodes the state costs of their node times weights.terminal.
#include <memory>
#include <vector>

#include "mpc/task.hpp"
#include "mpc/timeline.hpp"
#include "runtime/action.hpp"
#include "runtime/multibody/residual_visual.hpp"
#include "runtime/multibody/robot_binding.hpp"
#include "runtime/state_multibody.hpp"

namespace mpc {

/// A state and control trajectory over the timeline (N + 1 states, N controls, empty on impacts).
struct TrajectoryReference {
  std::vector<Eigen::VectorXd> xs, us;
};

struct TaskModelOptions {
  bool torque_limits = true;  // box on u at the URDF effort limits (for SolverBoxFDDP)
  // Empty: the posture cost pulls towards the start state and the control cost towards the
  // quasi-static torques. Otherwise towards this trajectory's state and controls at each node:
  // the receding horizon then tracks the offline plan where the task's costs leave it free.
  TrajectoryReference reference{};
  // The robot binding to build on (null: a new one). Models that take over another set's nodes
  // in a problem must share its binding: the nodes' data point at it (checkData).
  std::shared_ptr<const runtime::RobotBinding> robot{};
  // A re-solve of the plan resolved_plan from time resolve_from_s on (>= 0; resolveFrom): the
  // visual weight rises from 0 there to its full value visual_ramp_s later (smoothStep), and the
  // hand's force is held near resolved_plan's meanwhile (weights.hand_force, falling as the
  // visual weight rises). With three contacts the force is free but for the torques' small cost,
  // and a re-solve from 5.78 s pressed the hand from 46 to 200 N at its first node: the robot
  // then tracked that and lifted off the table. Without resolved_plan, the ramp alone.
  double resolve_from_s = -1;
  double visual_ramp_s = 1.0;
  TrajectoryReference resolved_plan{};
  // The task's targets minus those resolved_plan servoes (m, world): along the ramp the nodes'
  // targets move from resolved_plan's to the task's (smoothStep). A weight ramp alone still let
  // the re-solve turn the camera 54 px of 10 cm-shifted targets in 60 ms, loading the hand.
  Eigen::Vector3d targets_moved_by = Eigen::Vector3d::Zero();
};

struct TaskModels {
  std::shared_ptr<const runtime::RobotBinding> robot;
  std::shared_ptr<const runtime::StateMultibody> state;
  Eigen::VectorXd x0;             // (nx) start: the task's posture at rest
  StartKinematics start;
  Timeline timeline;
  std::vector<std::shared_ptr<const runtime::ActionModel>> running;   // per timeline node
  std::vector<std::shared_ptr<const runtime::ActionModel>> terminal;  // per node, and one at the end
  std::vector<Eigen::VectorXd> u_guess;  // per node: quasi-static torques (nu), empty for impacts
  // One residual shared by every node but those on a re-solve's ramp (targets_moved_by), which
  // keep their own targets: the window's setPoints moves the shared one's.
  std::shared_ptr<runtime::ResidualVisualPoints> visual;
  int hand_frame = -1, camera_frame = -1, left_foot_frame = -1, right_foot_frame = -1;

  int nuMax() const { return robot->nu; }
};

/// Throws std::runtime_error naming the task file and the field for names unknown to the robot.
TaskModels buildTaskModels(const Task& task, const TaskModelOptions& options = {});

/// Start kinematics of configuration q (feet placements, CoM, the hand contact frame).
StartKinematics startKinematics(const runtime::RobotBinding& robot, const Eigen::VectorXd& q, int left_foot,
                                int right_foot, int hand);

}  // namespace mpc
