// What evaluatePlan reports for plans whose outcome is known without a solve: the robot standing
// still at its start through a task that asks for a step.
#include <gtest/gtest.h>

#include <filesystem>

#include "mpc/plan_metrics.hpp"
#include "mpc/task_models.hpp"

namespace {

mpc::Task paperTask() { return mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml"); }

// Every node at the start state, with the quasi-static torques the models start from.
mpc::Plan standingStill(const mpc::TaskModels& m) {
  mpc::Plan p;
  p.xs.assign(m.timeline.size() + 1, m.x0);
  p.us = m.u_guess;
  return p;
}

}  // namespace

TEST(PlanMetrics, AStepNotTakenIsTheLeftFootsLandingError) {
  const mpc::Task task = paperTask();
  const mpc::TaskModels m = mpc::buildTaskModels(task);
  const mpc::PlanMetrics r = mpc::evaluatePlan(task, m, standingStill(m));
  EXPECT_NEAR(r.foot_landing_error_m, task.phases[1].swing.step.norm(), 1e-9);
}

TEST(PlanMetrics, TheRightFootsStepsCountToo) {
  mpc::Task task = paperTask();
  task.phases[0].com.over = "left_foot";
  task.phases[1].contacts = "left_foot_6d";
  task.phases[1].swing.contact = "right_foot";
  task.phases[1].swing.step = Eigen::Vector3d(0.0, -0.10, 0.0);
  const mpc::TaskModels m = mpc::buildTaskModels(task);
  const mpc::PlanMetrics r = mpc::evaluatePlan(task, m, standingStill(m));
  EXPECT_NEAR(r.foot_landing_error_m, 0.10, 1e-9);
}
