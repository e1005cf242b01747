#pragma once
// The phase timeline of a task: one entry per node of the whole motion with the contact set it
// runs, whether it is an impact (impulse) node, and the references of the costs active there.
// Built once from the task and the start posture's kinematics; the offline solve binds node i to
// entry i, the receding-horizon controller binds its node k to the entry active at t + k dt.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mpc/task.hpp"

namespace mpc {

/// A frame placement in the world: position and rotation R_WF.
struct Placement {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

/// Kinematics of the start posture that the references are built from.
struct StartKinematics {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Placement left_foot, right_foot;
  Eigen::Vector3d hand = Eigen::Vector3d::Zero();  // the hand contact frame's position
};

struct NodeRef {
  double t = 0;                 // s, start time of the node
  int phase = 0;                // index into Task::phases
  std::string contacts;         // contact set the node's dynamics enforce
  bool impulse = false;         // impact node: v+ from the impulse dynamics of `contacts`, no control
  std::string impact_contact;   // impact node: the contact it creates
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // CoM reference
  bool swing = false;           // swing-foot SE(3) tracking
  std::string swing_contact;
  Placement swing_ref;
  bool pre_impact = false;      // last node before an impact: swing foot / hand velocity to zero
  std::string pre_impact_contact;
  bool hand_track = false;      // hand position tracking (reach)
  double hand_progress = 0;     // reach: fraction of the phase done at the node's end, in (0, 1]
  bool hand_hold = false;       // hand kept near its start position (low weight)
  Eigen::Vector3d hand_ref = Eigen::Vector3d::Zero();
  bool hand_upright = false;    // from the reach on: the hand's up axis along the table normal
  bool hand_on_table = false;   // after the reach: the hand's contact point kept at the table point
  bool visual = false;
  // Contact references of the contacts that may be active (used by the set's members).
  Placement left_foot, right_foot;
  Eigen::Vector3d hand_contact = Eigen::Vector3d::Zero();
};

class Timeline {
 public:
  Timeline() = default;
  Timeline(const Task& task, const StartKinematics& start);

  int size() const { return static_cast<int>(nodes_.size()); }  // running nodes
  const NodeRef& node(int i) const { return nodes_[i]; }
  /// The terminal node's references (those of the last running node, no impulse).
  const NodeRef& terminal() const { return terminal_; }
  double duration() const { return duration_; }
  double dt() const { return dt_; }
  /// Index of the first node whose time is >= t (impulse nodes share the time of the next node
  /// and come first); clamped to [0, size()].
  int indexAt(double t) const;
  /// Index of the last impact node that creates contact `contact` (-1: none).
  int impactOf(const std::string& contact) const;
  /// Node times of the phase boundaries (start of each phase), for plots and metrics.
  const std::vector<double>& phaseStarts() const { return phase_starts_; }

 private:
  std::vector<NodeRef> nodes_;
  NodeRef terminal_;
  std::vector<double> phase_starts_;
  double duration_ = 0, dt_ = 0;
};

/// Smooth 0 -> 1 ramp with zero slope at both ends (3 s^2 - 2 s^3), s clamped to [0, 1].
double smoothStep(double s);

/// The hand's reach reference at phase fraction s in [0, 1]: from `from` up to height over_z,
/// across to above `to`, then down onto `to` (25 / 35 / 40 % of the phase, each leg at rest at its ends).
Eigen::Vector3d reachReference(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double over_z, double s);

}  // namespace mpc
