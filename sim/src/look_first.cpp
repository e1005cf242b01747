#include "sim/look_first.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "mpc/target_look.hpp"
#include "runtime/talos/talos_binding.hpp"
#include "sim/hold_controller.hpp"
#include "sim/talos_model.hpp"

namespace sim::talos {

std::vector<Eigen::Vector2d> LookOptions::defaultHandOffsets() {
  std::vector<Eigen::Vector2d> grid;
  for (double forward : {0.0, 0.06, 0.12})
    for (double right : {0.0, 0.04, 0.08}) grid.emplace_back(forward, -right);
  return grid;
}

LookFirst look_and_choose_stance(const Scenario& sc, const mpc::Task& task, const RunInputs& inputs,
                                 const RunOptions& run, const LookOptions& look, const mpc::PlanOptions& plan) {
  Eigen::VectorXd posture = srdf_posture(inputs.srdf, sc.posture);
  const auto names = joint_names();
  const auto head = std::find(names.begin(), names.end(), "head_1_joint");
  if (head == names.end()) throw std::runtime_error("look: the model has no head_1_joint");
  posture[7 + (head - names.begin())] = look.head_pitch_rad;
  HoldController hold(posture, HoldController::Gains{});
  const double settle_s = 0.5 * look.duration_s;
  mpc::TargetLook looker(task, runtime::talos::makeBinding(), hold, settle_s);

  Scenario look_sc = sc;
  look_sc.push_force.setZero();
  RunOptions look_run = run;
  look_run.duration = look.duration_s;
  RunLog log;
  const Metrics m = run_closed_loop(look_sc, looker, look_run, inputs, log);
  if (m.fell) throw std::runtime_error(fmt::format("look: the robot fell ({}) at {:.2f} s", m.fall_reason, m.fall_time));
  LookFirst lf;
  lf.fits = looker.fits();
  const auto shift = looker.targetShift();
  if (!shift)
    throw std::runtime_error(fmt::format("look: no frame saw all four target points from {:.2f} to {:.2f} s with "
                                         "head_1_joint at {:.2f} rad",
                                         settle_s, look.duration_s, look.head_pitch_rad));
  lf.target_shift = *shift;

  const auto t0 = std::chrono::steady_clock::now();
  lf.choice = mpc::chooseHandPoint(mpc::withTargetsShifted(task, lf.target_shift), look.hand_offsets, plan);
  lf.choice_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return lf;
}

}  // namespace sim::talos
