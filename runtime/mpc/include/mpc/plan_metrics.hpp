#pragma once
// What a solved plan achieved, recomputed from its states and torques with the generated kernels
// (forward kinematics, CoM, contact dynamics for the forces): never from the solver's own
// bookkeeping. Also the writers of metrics.json, trajectory.csv and signals.csv.
#include <array>
#include <filesystem>
#include <vector>

#include "mpc/offline_plan.hpp"
#include "mpc/task.hpp"
#include "mpc/task_models.hpp"

namespace mpc {

/// Per running node (impact nodes are skipped in the signals).
struct NodeSignals {
  double t = 0;
  int node = 0;                      // timeline index
  Eigen::Vector3d com, com_ref;      // m
  std::array<double, 4> visual_err_px{};  // |s_i - s*_i| (px); NaN if the point is behind the camera
  Eigen::Vector3d hand;              // hand contact frame position (m)
  // Contact forces in each contact frame's axes (zero when the contact is not active):
  Eigen::Matrix<double, 6, 1> f_left = Eigen::Matrix<double, 6, 1>::Zero();   // [f (N); torque (N m)]
  Eigen::Matrix<double, 6, 1> f_right = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d f_hand = Eigen::Vector3d::Zero();                             // N
  bool hand_in_contact = false;
};

struct PlanMetrics {
  bool converged = false;
  int iterations = 0;
  double solve_time_s = 0, cost_final = 0, gap_final = 0, stop_final = 0;
  std::array<double, 4> visual_error_px_final{};
  double visual_error_px_final_max = 0;
  double hand_position_error_m = 0;      // final hand frame position vs the task's contact point
  double com_tracking_error_rms_m = 0;   // over the running nodes
  double com_tracking_error_max_m = 0;
  double max_joint_limit_violation = 0;  // rad, over every state
  double max_torque_ratio = 0;           // max |u_j| / effort_j over the running nodes
  double hand_force_peak_n = 0;          // max |f_hand| over the three-contact nodes
  double hand_force_final_n = 0;         // |f_hand| on the last running node
  double foot_landing_error_m = 0;       // max over the soles: final position vs start + own steps
  std::vector<NodeSignals> signals;
};

PlanMetrics evaluatePlan(const Task& task, const TaskModels& m, const Plan& plan);

/// Image features (u, v) px of the task's points at configuration q; Z <= 0 gives NaN.
std::array<Eigen::Vector2d, 4> projectTargets(const Task& task, const TaskModels& m, const Eigen::VectorXd& q);

void writeMetricsJson(const std::filesystem::path& file, const Task& task, const PlanMetrics& metrics,
                      const Plan& plan);
/// t, q (nq), v (nv), tau (nu), contact forces (f_left_foot_{x,y,z,tx,ty,tz}, f_right_foot_..., f_right_hand_{x,y,z}).
void writeTrajectoryCsv(const std::filesystem::path& file, const TaskModels& m, const PlanMetrics& metrics,
                        const Plan& plan);
/// t, CoM and reference, visual error per point, hand position.
void writeSignalsCsv(const std::filesystem::path& file, const PlanMetrics& metrics);

}  // namespace mpc
