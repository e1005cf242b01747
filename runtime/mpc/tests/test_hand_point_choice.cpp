// The hand's table point chosen by whole-plan cost, for targets known before the plan.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "mpc/hand_point_choice.hpp"

namespace {

mpc::Task paperTask() { return mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml"); }

}  // namespace

TEST(HandPointChoice, MovesTheHandPointOnlyAndRejectsAPointOffTheTable) {
  const mpc::Task task = paperTask();
  const mpc::Task moved = mpc::withHandPointMoved(task, Eigen::Vector2d(0.12, -0.08));
  EXPECT_LT((moved.hand_contact_W - task.hand_contact_W - Eigen::Vector3d(0.12, -0.08, 0)).norm(), 1e-15);
  EXPECT_EQ(moved.visual.points_W[0], task.visual.points_W[0]);
  // The table's near edge is at x = 0.34 m, the task's point at 0.40 m.
  try {
    mpc::chooseHandPoint(task, {Eigen::Vector2d::Zero(), Eigen::Vector2d(-0.10, 0)}, {});
    FAIL() << "a point 4 cm off the table's near edge was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("off the table"), std::string::npos) << what;
    EXPECT_NE(what.find("paper.yaml"), std::string::npos) << what;
  }
  EXPECT_THROW(mpc::chooseHandPoint(task, {}, {}), std::invalid_argument);
}

// With the targets 10 cm further forward, the hand 12 cm forward and 8 cm right of the task's
// point gives the lower cost and the smaller image error (386 / 1.73 px against 462 / 2.12 px when
// measured; in closed loop the first meets every target, the second ends over 2 px).
TEST(HandPointChoice, KeepsThePointWhosePlanCostsLeastForTargetsFurtherForward) {
  const mpc::Task task = mpc::withTargetsShifted(paperTask(), Eigen::Vector3d(0.1, 0, 0));
  const mpc::HandPointChoice c =
      mpc::chooseHandPoint(task, {Eigen::Vector2d::Zero(), Eigen::Vector2d(0.12, -0.08)}, {});
  ASSERT_EQ(c.candidates.size(), 2u);
  ASSERT_TRUE(c.candidates[0].converged);
  ASSERT_TRUE(c.candidates[1].converged);
  EXPECT_EQ(c.best, 1);
  EXPECT_LT(c.candidates[1].cost, c.candidates[0].cost);
  EXPECT_LT(c.candidates[1].visual_error_px, c.candidates[0].visual_error_px);
  EXPECT_LT(c.candidates[1].visual_error_px, 2.0);
  EXPECT_EQ(c.plan.xs.size(), c.plan.us.size() + 1);
  EXPECT_EQ(c.plan.result.cost, c.candidates[1].cost);
}
