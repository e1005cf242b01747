// What a closed-loop run logs and measures of the robot and its task: the log's columns, one row
// per log sample, and the task's end state (the image error at the true camera pose, the hand's
// distance to its table point). No allocation per row. The run's other metrics: RunOutcome
// (contacts), add_replan_metrics and task_success (closed_loop.cpp).
#pragma once
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "run_outcome.hpp"
#include "sim/closed_loop.hpp"
#include "sim/robot_description.hpp"
#include "sim/world.hpp"

namespace sim::talos {

class RunRecorder {
 public:
  // points_W: the targets where the world has them (shifted). Lays out log.columns.
  RunRecorder(const Scenario& sc, const RobotDescription& robot, const std::vector<std::string>& joints,
              const std::vector<Eigen::Vector3d>& points_W, RunLog& log);

  Eigen::Isometry3d camera_pose(const World& world) const;  // X_WC of the camera frame

  // One row of log.columns at sim time t: q measured, q_ref the policy's, plan_age the age of the
  // policy's state.
  void record(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& q_ref, double plan_age, const World& world,
              const RunOutcome& outcome, std::vector<double>& row);

  // visual_error_px_final, points_seen_final, hand_position_error_m from the world at the end,
  // and visual_error_px_rms_last_1s from the log's last second.
  void measure_end(const World& world, const RunLog& log, Metrics& m) const;

 private:
  Eigen::Vector3d hand_position(const World& world) const;

  const Scenario& sc_;
  std::vector<Eigen::Vector3d> points_W_;
  LinkPlacement cam_link_, hand_link_;
  std::string hand_frame_;      // the hand contact's frame
  Eigen::Vector3d hand_point_;  // its origin in the hand link
  int hand_frame_index_;
  int sole_frame_index_[2];
  std::vector<int> head_q_;  // configuration indices of the head's joints
  size_t visual_error_column_ = 0;
  Eigen::VectorXd com_, com_ref_, Jcom_, placements_, placements_ref_;
};

}  // namespace sim::talos
