// A closed-loop scenario: the world (table, contact parameters), the camera and its targets,
// the hand's contact target, disturbances, duration and the success thresholds. The task part
// (table, targets, desired image positions, hand contact point, friction, phase durations) is
// the task file the planner reads too (models/talos/tasks/<scenario>.yaml).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mpc/task.hpp"
#include "sim/camera.hpp"
#include "sim/world.hpp"

namespace sim {

struct Scenario {
  std::string name;
  std::string task_file;
  double duration = 9.0;                   // s (sum of the task's phases unless cut)
  WorldConfig world;
  CameraConfig camera;
  std::string camera_link = "rgbd_rgb_optical_frame";
  std::string hand_link = "wrist_right_ft_tool_link";  // its subtree (the gripper) may touch the table
  std::string hand_contact = "right_hand";            // the task's hand contact; its frame is the hand point
  std::vector<std::string> foot_links{"left_sole_link", "right_sole_link"};
  std::vector<Eigen::Vector3d> points_W;   // visual targets, world
  std::vector<Eigen::Vector2d> desired_px; // their desired image positions
  Eigen::Vector3d hand_target = Eigen::Vector3d::Zero();  // hand contact point, world
  Eigen::Vector3d target_shift = Eigen::Vector3d::Zero(); // applied to the targets in the world
  // The part of target_shift the controller's task already has (a look before the plan measured
  // it): the controller's estimate is of the rest.
  Eigen::Vector3d planned_target_shift = Eigen::Vector3d::Zero();
  std::string posture = "half_sitting";
  double control_rate_hz = 1000.0;         // policy evaluation and setpoint streaming
  // Push on the base: force (world, N) during [push_time, push_time + push_duration).
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();
  double push_time = 1.0, push_duration = 0.1;
  // Outcome thresholds.
  double fall_base_height = 0.5;           // m
  double success_visual_px = 10.0;         // final max error over the points
  double success_hand_m = 0.03;            // final hand distance to its target
  double success_hand_force_n = 5.0;       // final normal force on the table
};

// <task_dir>/<name>.yaml, or task_file if it is not empty.
std::string task_path(const std::string& name, const std::string& task_dir, const std::string& task_file = "");

// The scenario of a task (the planner's file, validated by mpc::loadTask), with the defaults above
// for the rest.
Scenario scenario_from_task(const mpc::Task& task, const std::string& name);

// scenario_from_task of mpc::loadTask(task_path(...)): throws std::runtime_error naming the file
// and the field on malformed input.
Scenario load_scenario(const std::string& name, const std::string& task_dir, const std::string& task_file = "");

}  // namespace sim
