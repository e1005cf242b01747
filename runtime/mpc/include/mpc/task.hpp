#pragma once
// The task description file (models/talos/tasks/*.yaml): start posture, camera, table, visual
// targets, weights and the phase list of a multi-contact motion. Loaded once at set-up; every
// error names the file and the field. Geometry is in the world frame W (z up, ground z = 0).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "runtime/multibody/integrator.hpp"

namespace mpc {

/// Pin-hole camera attached to a generated operational frame (optical: z forward, x right, y down).
struct CameraSpec {
  std::string frame;       // operational frame name (kernels' frame_names)
  int width = 0, height = 0;  // px
  double fx = 0, fy = 0, cx = 0, cy = 0;  // px
};

/// Horizontal table top (an axis-aligned box under it); the hand's contact point lies on it.
struct TableSpec {
  double top_height = 0;     // m, z of the top
  Eigen::Vector2d center{0, 0};  // m, xy of the top's centre
  Eigen::Vector2d size{0, 0};    // m, extent along x and y
  /// xy (m, world) lies over the top, its edges included.
  bool covers(const Eigen::Vector2d& xy) const {
    return ((xy - center).array().abs() <= 0.5 * size.array()).all();
  }
};

/// Four world points and where the camera should see them.
struct VisualSpec {
  std::array<Eigen::Vector3d, 4> points_W;  // m
  std::array<Eigen::Vector2d, 4> desired_px;  // (u, v) px
};

/// Cost weights (squared residuals times weight / 2). Posture weights per joint group.
struct WeightSpec {
  double com = 0;            // CoM position tracking (m)
  double foot = 0;           // swing foot SE(3) tracking (m, rad)
  double foot_impact_velocity = 0;  // swing foot velocity at the node before an impact (m/s, rad/s)
  double hand = 0;           // hand position tracking while reaching (m)
  double hand_hold = 0;      // hand kept near its start before the reach (m)
  double hand_impact = 0;    // the hand's touch-down impulse on its impact node (N s)
  double hand_orientation = 0;  // the hand's up axis along the table normal, from the reach on (unit vector)
  double hand_angular_velocity = 0;  // the hand's angular velocity over the reach's last 0.3 s (rad/s)
  double hand_angular_velocity_on_table = 0;  // ... while it rests on the table (the file's default: hand_angular_velocity)
  double hand_above_table = 0;  // the hand's contact point below the table top while reaching over it (m)
  double hand_contact = 0;   // the hand's contact point at the table point while in contact (m)
  double hand_load_ramp = 0;  // offline: the hand's force at the touch-down, the weight falling to 0 over a ramp (N)
  double arm_touchdown_velocity = 0;  // the reaching arm's joint velocities over the reach's last 0.3 s and
                                      // the first 0.1 s on the table (rad/s; hand_contact.arm_joints)
  double hand_force = 0;     // receding horizon: the hand's contact force about the plan's (N)
  double posture_base = 0, posture_legs = 0, posture_torso = 0, posture_arms = 0, posture_head = 0;
  double velocity = 0;       // joint-space velocity regularisation
  double control = 0;        // torque regularisation (N m)
  double torque_limits = 0;  // quadratic barrier outside 99.5 % of the URDF effort limits (N m)
  double joint_limits = 0;   // quadratic barrier outside the position limits (rad)
  double friction = 0;       // friction-cone violation of the hand and feet forces (N)
  double center_of_pressure = 0;  // feet's CoP outside foot_support (N m)
  double yaw_moment = 0;     // feet's yaw moment beyond what friction holds on foot_support (N m)
  double visual = 0;         // image error (px)
  double terminal = 1;       // multiplier of the last node's state costs
  double plan_tracking = 1;  // multiplier of the posture weights when the posture reference is the offline plan
};

/// A reference for the CoM: xy over a contact's start position (or the feet's midpoint), plus an
/// offset; z = start CoM height plus offset z. Absent: the previous phase's target is kept.
struct ComGoal {
  bool set = false;
  std::string over;              // "left_foot", "right_foot" or "feet"
  Eigen::Vector3d offset{0, 0, 0};  // m
};

/// The swing foot moves by `step` (world) from its start placement along an arc of `apex` height.
struct SwingGoal {
  bool set = false;
  std::string contact;           // contact name of the swing foot
  Eigen::Vector3d step{0, 0, 0};   // m
  double apex = 0;               // m
};

struct PhaseSpec {
  std::string name;
  double duration = 0;           // s
  std::string contacts;          // contact set name (kernels' contact sets)
  ComGoal com;
  SwingGoal swing;
  bool hand_reach = false;       // the hand goes to the table contact point during this phase
  bool visual = false;           // the image-error cost is active
  bool impact_at_end = false;    // the phase ends with an impact into the next phase's contact set
};

struct Task {
  std::filesystem::path file;    // the task file (absolute)
  std::filesystem::path srdf;    // resolved against the task file's folder
  std::string posture;           // SRDF group_state of the start (and reference) posture
  double dt = 0;                 // s, node period
  runtime::Integrator integrator = runtime::Integrator::SemiImplicitEuler;  // of the contact nodes
  CameraSpec camera;
  TableSpec table;
  std::string hand_contact_name; // contact (of the options' contacts) that touches the table
  Eigen::Vector3d hand_contact_W{0, 0, 0};  // m, point on the table top
  double hand_clearance = 0;  // m, height above the table top at which the reach crosses over the table
  std::vector<std::string> hand_arm_joints;  // the joints that carry the hand from the torso (arm_touchdown_velocity)
  Eigen::Vector3d hand_up_axis{0, 0, 1};  // axis of the hand's contact frame (its own axes) kept along the table normal
  VisualSpec visual;
  WeightSpec weights;
  double baumgarte_kp = 0, baumgarte_kd = 0;  // contact stabilisation gains [1/s^2, 1/s]
  double friction_mu = 0;        // friction coefficient (feet and hand)
  Eigen::Vector2d foot_support{0, 0};  // m, half length and half width of the soles' CoP region
  std::vector<PhaseSpec> phases;

  double duration() const;       // s, sum of the phases
};

/// Loads and validates a task file. Throws std::runtime_error naming the file and the field.
Task loadTask(const std::filesystem::path& file);

/// The task with its four target points moved by shift (m, world).
Task withTargetsShifted(const Task& task, const Eigen::Vector3d& shift);

}  // namespace mpc
