// The look-first stance planner's look in the ODE world: standing with the head down, the camera
// measures targets moved 10 cm in any direction to millimetres under pixel noise; a look that
// sees no target fails before any plan; and the stance it leads to is the planning task with the
// measured targets and the chosen hand point.
#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>

#include "mpc/target_look.hpp"
#include "mpc/task.hpp"
#include "runtime/talos/talos_binding.hpp"
#include "sim/closed_loop.hpp"
#include "sim/hold_controller.hpp"
#include "sim/look_first.hpp"
#include "sim/scenario.hpp"
#include "sim_test_support.hpp"

namespace {

const sim::talos::RunInputs& runInputs() {
  static const sim::talos::RunInputs in = sim::talos::load_run_inputs(sim_test::inputs().paths, SIM_BUS_CONFIG);
  return in;
}

const mpc::Task& paperTask() {
  static const mpc::Task task = mpc::loadTask(sim::task_path("paper", SIM_TALOS_TASK_DIR));
  return task;
}

TEST(LookFirst, TheLookMeasuresTargetsShiftedAnyWayToMillimetres) {
  const sim::talos::LookOptions look;
  Eigen::VectorXd posture = sim_test::inputs().half_sitting;
  posture[7 + 30] = look.head_pitch_rad;  // head_1_joint
  for (const Eigen::Vector3d& shift : {Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(-0.1, 0, 0),
                                      Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0, -0.1, 0)}) {
    sim::Scenario sc = sim::scenario_from_task(paperTask(), "paper");
    sc.target_shift = shift;
    sc.camera.pixel_noise_px = 0.5;
    sim::talos::HoldController hold(posture, {});
    mpc::TargetLook looker(paperTask(), runtime::talos::makeBinding(), hold, 0.5 * look.duration_s);
    sim::talos::RunOptions run;
    run.duration = look.duration_s;
    sim::talos::RunLog log;
    const sim::talos::Metrics m = sim::talos::run_closed_loop(sc, looker, run, runInputs(), log);
    ASSERT_TRUE(looker.targetShift().has_value());
    const double error = (*looker.targetShift() - shift).norm();
    std::printf("[ figures ] look at targets shifted (%.2f, %.2f) m: %d fits, error %.2f mm\n", shift.x(), shift.y(),
                looker.fits(), 1e3 * error);
    EXPECT_FALSE(m.fell) << m.fall_reason;
    EXPECT_EQ(looker.fits(), 15);  // every frame of the last 0.5 s at 30 Hz
    EXPECT_LT(error, 3e-3);
    const auto& reported = looker.last_report().target_shift;
    EXPECT_EQ(Eigen::Vector3d(reported[0], reported[1], reported[2]), *looker.targetShift());
  }
}

TEST(LookFirst, ALookThatSeesNoTargetFailsBeforeAnyPlan) {
  sim::talos::LookOptions look;
  look.head_pitch_rad = -0.26;  // looking up, over the table
  const sim::Scenario sc = sim::scenario_from_task(paperTask(), "paper");
  try {
    sim::talos::look_and_choose_stance(sc, paperTask(), runInputs(), {}, look, {});
    FAIL() << "expected no fit";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no frame saw all four target points"), std::string::npos) << e.what();
  }
}

TEST(LookFirst, TheStanceIsTheTaskWithTheMeasuredTargetsAndTheChosenHandPoint) {
  sim::talos::LookOptions look;
  look.hand_offsets = {Eigen::Vector2d(0.12, -0.08)};  // one whole plan: the choice itself is mpc's test
  sim::Scenario sc = sim::scenario_from_task(paperTask(), "paper");
  sc.target_shift = Eigen::Vector3d(0.1, 0, 0);
  const sim::talos::LookFirst lf = sim::talos::look_and_choose_stance(sc, paperTask(), runInputs(), {}, look, {});
  std::printf("[ figures ] stance: shift (%.4f, %.4f, %.4f) m, plan cost %.3f, %.2f px, %.1f s\n", lf.target_shift.x(),
              lf.target_shift.y(), lf.target_shift.z(), lf.choice.candidates[0].cost, lf.choice.candidates[0].visual_error_px,
              lf.choice_wall_s);
  EXPECT_LT((lf.target_shift - sc.target_shift).norm(), 1e-3);
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(lf.choice.task.visual.points_W[i].isApprox(paperTask().visual.points_W[i] + lf.target_shift, 1e-12));
  EXPECT_TRUE(lf.choice.task.hand_contact_W.isApprox(paperTask().hand_contact_W + Eigen::Vector3d(0.12, -0.08, 0), 1e-12));
  ASSERT_EQ(lf.choice.best, 0);
  EXPECT_TRUE(lf.choice.candidates[0].converged);
  EXPECT_LT(lf.choice.candidates[0].visual_error_px, 2.0);  // 1.73 px with these targets (docs/sim.md)
}

}  // namespace
