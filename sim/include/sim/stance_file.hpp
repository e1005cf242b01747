// stance.json: the stance the look chose (the targets it measured, the hand's table point), with
// the look's fits and every candidate plan's figures; and that stance read back, so that the
// motion runs again without the look and its plans (talos_sim --stance-from). The stance's
// numbers are written to round-trip: the task read back is the look's to the bit, and so is its
// plan and the run.
#pragma once
#include <Eigen/Core>
#include <string>

#include "mpc/task.hpp"
#include "sim/look_first.hpp"
#include "sim/scenario.hpp"

namespace sim::talos {

struct Stance {
  Eigen::Vector3d target_shift = Eigen::Vector3d::Zero();  // measured, m, world, from the task's points
  Eigen::Vector3d hand_point = Eigen::Vector3d::Zero();    // m, world, on the table top
};

/// stance.json: the look's measurement against the world's shift, and every candidate's plan.
void write_stance_json(const std::string& path, const Scenario& sc, const LookFirst& lf);

/// The stance of a stance.json; throws std::runtime_error naming the file and the field.
Stance read_stance_json(const std::string& path);

/// planning_task with the stance's targets and hand point. Throws std::runtime_error naming path
/// if the hand point is not on planning_task's table top (a stance for another table).
mpc::Task task_with_stance(const mpc::Task& planning_task, const Stance& stance, const std::string& path);

}  // namespace sim::talos
