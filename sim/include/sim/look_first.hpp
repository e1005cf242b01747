// The look-first stance planner in the simulator: before the motion, the robot stands with its
// head pitched down and holds the posture (HoldController) while mpc::TargetLook measures the
// targets from the camera; the task is then planned for the measured targets with the hand's table
// point of least whole-plan cost among candidates (mpc::chooseHandPoint).
//
// The look is its own episode in a fresh world from the same standing start: the motion's run
// then starts standing at rest, as the robot would after raising its head again while the plans
// are solved (one and a half minutes on two cores), and the task's timeline, push and metrics keep
// their times.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mpc/hand_point_choice.hpp"
#include "mpc/task.hpp"
#include "sim/closed_loop.hpp"
#include "sim/scenario.hpp"

namespace sim::talos {

struct LookOptions {
  double duration_s = 1.0;   // of the look; the frames of its second half are fitted (the head at rest)
  // head_1_joint (pitch, down positive): every scenario's four points are in view from the start
  // posture at 0.78 rad (docs/journal/sim.md, twenty-seventh session).
  double head_pitch_rad = 0.78;
  // The hand points tried, from the task's (m, world xy): forward 0 to 12 cm by 6, right 0 to
  // 8 cm by 4 (its choices met every target on the meshes in 23 of 27 runs, docs/sim.md).
  std::vector<Eigen::Vector2d> hand_offsets = defaultHandOffsets();
  static std::vector<Eigen::Vector2d> defaultHandOffsets();
};

struct LookFirst {
  int fits = 0;                // frames that saw all four points after settling
  Eigen::Vector3d target_shift = Eigen::Vector3d::Zero();  // measured, m, world, from the task's points
  mpc::HandPointChoice choice;  // its task: the planning task with the measured targets and the chosen hand point
  double choice_wall_s = 0;    // the candidates' plans
};

/// Runs the look on sc's world and camera (sc's disturbances are not applied: it ends before
/// them) and chooses the stance for task (the planning task: sc's table). Throws
/// std::runtime_error if no frame saw all four points, or the look fell.
LookFirst look_and_choose_stance(const Scenario& sc, const mpc::Task& task, const RunInputs& inputs,
                                 const RunOptions& run, const LookOptions& look, const mpc::PlanOptions& plan);

}  // namespace sim::talos
