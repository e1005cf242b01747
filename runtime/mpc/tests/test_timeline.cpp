// The phase timeline of the paper's task: node counts, contact sets, impulse nodes, and the
// references (CoM ramp, swing arc with its apex and landing, hand reach ending on the table).
#include <gtest/gtest.h>

#include <filesystem>

#include "mpc/timeline.hpp"

namespace {

mpc::StartKinematics start() {
  mpc::StartKinematics s;
  s.com = Eigen::Vector3d(-0.003, 0.001, 0.877);
  s.left_foot.p = Eigen::Vector3d(-0.009, 0.085, 0.0);
  s.right_foot.p = Eigen::Vector3d(-0.009, -0.085, 0.0);
  s.hand = Eigen::Vector3d(0.099, -0.427, 0.808);
  return s;
}

}  // namespace

TEST(Timeline, PaperPhases) {
  const mpc::Task task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
  const mpc::Timeline tl(task, start());
  // 900 running nodes of 10 ms plus one impulse node per impact (foot landing, hand touch).
  ASSERT_EQ(tl.size(), 902);
  EXPECT_NEAR(tl.duration(), 9.0, 1e-12);
  int impulses = 0;
  for (int i = 0; i < tl.size(); ++i) impulses += tl.node(i).impulse;
  EXPECT_EQ(impulses, 2);

  // Phase 1: CoM ramps from the start to over the right foot, 2 cm lower; ends exactly there.
  EXPECT_NEAR((tl.node(0).com - start().com).norm(), 0.0, 1e-3);
  const Eigen::Vector3d com1 = tl.node(119).com;
  EXPECT_NEAR(com1.x(), -0.009, 1e-12);
  EXPECT_NEAR(com1.y(), -0.085, 1e-12);
  EXPECT_NEAR(com1.z(), 0.877 - 0.02, 1e-12);
  EXPECT_EQ(tl.node(119).contacts, "feet_2x6d");

  // Phase 2: single support, the swing reference rises to the 10 cm apex mid-phase and lands
  // 15 cm ahead; the last node asks for zero foot velocity, then the impulse node.
  EXPECT_EQ(tl.node(120).contacts, "right_foot_6d");
  EXPECT_TRUE(tl.node(120).swing);
  double apex = 0;
  for (int i = 120; i < 200; ++i) apex = std::max(apex, tl.node(i).swing_ref.p.z());
  EXPECT_NEAR(apex, 0.10, 1e-9);
  EXPECT_NEAR(tl.node(199).swing_ref.p.x(), -0.009 + 0.15, 1e-12);
  EXPECT_NEAR(tl.node(199).swing_ref.p.z(), 0.0, 1e-12);
  EXPECT_TRUE(tl.node(199).pre_impact);
  EXPECT_EQ(tl.node(199).pre_impact_contact, "left_foot");
  EXPECT_TRUE(tl.node(200).impulse);
  EXPECT_EQ(tl.node(200).impact_contact, "left_foot");
  EXPECT_EQ(tl.node(200).contacts, "feet_2x6d");
  EXPECT_NEAR(tl.node(200).t, 2.0, 1e-12);
  // After the landing the left foot's contact reference is the landing placement.
  EXPECT_NEAR(tl.node(201).left_foot.p.x(), -0.009 + 0.15, 1e-12);
  EXPECT_NEAR(tl.node(201).t, 2.0, 1e-12);
  EXPECT_EQ(tl.indexAt(2.0), 200);  // the impulse node comes first at its time

  // Phase 3: the hand reference ends on the table contact point; impulse into three contacts.
  const int last_reach = tl.indexAt(5.0) - 1;
  EXPECT_TRUE(tl.node(last_reach).hand_track);
  EXPECT_NEAR((tl.node(last_reach).hand_ref - task.hand_contact_W).norm(), 0.0, 1e-12);
  EXPECT_TRUE(tl.node(last_reach).pre_impact);
  EXPECT_EQ(tl.node(last_reach).pre_impact_contact, "right_hand");
  EXPECT_TRUE(tl.node(tl.indexAt(5.0)).impulse);
  EXPECT_EQ(tl.node(tl.indexAt(5.0)).impact_contact, "right_hand");
  EXPECT_EQ(tl.node(tl.indexAt(5.0)).contacts, "feet_2x6d_right_hand_3d");
  // The gripper points down from the reach on; the contact point is held after the impact.
  EXPECT_FALSE(tl.node(last_reach - 200).hand_upright);
  EXPECT_TRUE(tl.node(last_reach).hand_upright);
  EXPECT_FALSE(tl.node(last_reach).hand_on_table);
  EXPECT_TRUE(tl.node(tl.size() - 1).hand_upright);
  EXPECT_TRUE(tl.node(tl.size() - 1).hand_on_table);
  // Before the reach the hand holds its start position; in phase 4 the visual cost is on.
  EXPECT_TRUE(tl.node(50).hand_hold);
  EXPECT_FALSE(tl.node(tl.size() - 1).hand_hold);
  EXPECT_TRUE(tl.node(tl.size() - 1).visual);
  EXPECT_FALSE(tl.node(last_reach).visual);
  EXPECT_TRUE(tl.terminal().visual);
  EXPECT_FALSE(tl.terminal().impulse);
}

// The reach goes up to the crossing height, across, then straight down onto the point, at rest
// at both ends; it never dips under the crossing height while over the way between the points.
TEST(Timeline, ReachReferenceClearsTheEdgeAndLandsVertically) {
  const Eigen::Vector3d from(0.16, -0.47, 0.65), to(0.40, -0.42, 0.75);
  const double over = 0.87;
  EXPECT_NEAR((mpc::reachReference(from, to, over, 0.0) - from).norm(), 0.0, 1e-12);
  EXPECT_NEAR((mpc::reachReference(from, to, over, 1.0) - to).norm(), 0.0, 1e-12);
  const double h = 1e-6;
  for (double s : {h, 1.0 - h})
    EXPECT_LT((mpc::reachReference(from, to, over, s) - mpc::reachReference(from, to, over, s - h)).norm() / h, 1e-3);
  for (double s = 0.25; s <= 0.6; s += 0.01) EXPECT_NEAR(mpc::reachReference(from, to, over, s).z(), over, 1e-12);
  for (double s = 0.6; s <= 1.0; s += 0.01) {
    const Eigen::Vector3d p = mpc::reachReference(from, to, over, s);
    EXPECT_NEAR((p.head<2>() - to.head<2>()).norm(), 0.0, 1e-12) << "the descent is vertical";
  }
}

TEST(Timeline, SmoothStep) {
  EXPECT_DOUBLE_EQ(mpc::smoothStep(-1), 0);
  EXPECT_DOUBLE_EQ(mpc::smoothStep(0.5), 0.5);
  EXPECT_DOUBLE_EQ(mpc::smoothStep(2), 1);
  // Zero slope at both ends.
  EXPECT_NEAR((mpc::smoothStep(1e-4) - mpc::smoothStep(0)) / 1e-4, 0, 1e-3);
  EXPECT_NEAR((mpc::smoothStep(1) - mpc::smoothStep(1 - 1e-4)) / 1e-4, 0, 1e-3);
}
