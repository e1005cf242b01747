// The task loader: the paper's file loads with the values it states, and broken files are
// rejected with the file and the field named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <Eigen/Geometry>

#include "mpc/task.hpp"

namespace {

const std::filesystem::path kPaper = std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml";

std::string readAll(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Writes the paper's file with one substring replaced, next to the original (relative paths hold),
// named after the test: ctest runs the tests of this file side by side.
std::filesystem::path variant(const std::string& from, const std::string& to) {
  std::string text = readAll(kPaper);
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const auto p = kPaper.parent_path() /
                 (std::string(".test_variant_") + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml");
  std::ofstream(p) << text;
  return p;
}

std::string errorOf(const std::filesystem::path& p) {
  try {
    mpc::loadTask(p);
  } catch (const std::runtime_error& e) {
    std::filesystem::remove(p);
    return e.what();
  }
  std::filesystem::remove(p);
  return "";
}

}  // namespace

TEST(Task, PaperFileLoads) {
  const mpc::Task t = mpc::loadTask(kPaper);
  EXPECT_EQ(t.posture, "half_sitting");
  EXPECT_TRUE(std::filesystem::exists(t.srdf));
  EXPECT_DOUBLE_EQ(t.dt, 0.01);
  EXPECT_EQ(t.integrator, runtime::Integrator::SemiImplicitEuler);  // the default: the file names none
  EXPECT_EQ(t.camera.width, 640);
  EXPECT_EQ(t.camera.height, 480);
  EXPECT_DOUBLE_EQ(t.camera.fx, 525);
  EXPECT_DOUBLE_EQ(t.camera.cy, 240);
  EXPECT_DOUBLE_EQ(t.table.top_height, 0.75);
  EXPECT_DOUBLE_EQ(t.hand_contact_W.z(), 0.75);
  EXPECT_EQ(t.hand_contact_name, "right_hand");
  ASSERT_EQ(t.phases.size(), 5u);
  EXPECT_EQ(t.phases[1].contacts, "right_foot_6d");
  EXPECT_TRUE(t.phases[1].swing.set);
  EXPECT_DOUBLE_EQ(t.phases[1].swing.apex, 0.10);
  EXPECT_TRUE(t.phases[3].impact_at_end);
  EXPECT_TRUE(t.phases[4].visual);
  EXPECT_NEAR(t.duration(), 9.0, 1e-12);
  // The gripper's turn on the table weighs, unless the file says otherwise, what it weighs over
  // the reach's end.
  EXPECT_DOUBLE_EQ(t.weights.hand_angular_velocity, 1e2);
  EXPECT_DOUBLE_EQ(t.weights.hand_angular_velocity_on_table, 1e2);
  ASSERT_EQ(t.hand_arm_joints.size(), 7u);
  EXPECT_EQ(t.hand_arm_joints.front(), "arm_right_1_joint");
  EXPECT_EQ(t.hand_arm_joints.back(), "arm_right_7_joint");
  EXPECT_DOUBLE_EQ(t.weights.arm_touchdown_velocity, 1e1);
}

TEST(Task, TheTurnOnTheTableHasItsOwnWeightIfTheFileGivesOne) {
  const auto p = variant("  hand_angular_velocity: 1.0e+2",
                         "  hand_angular_velocity_on_table: 1.0e+3\n  hand_angular_velocity: 1.0e+2");
  const mpc::Task t = mpc::loadTask(p);
  std::filesystem::remove(p);
  EXPECT_DOUBLE_EQ(t.weights.hand_angular_velocity, 1e2);
  EXPECT_DOUBLE_EQ(t.weights.hand_angular_velocity_on_table, 1e3);
}

TEST(Task, AWeightTheFileLeavesOutTakesItsDefault) {
  const auto p = variant("  terminal: 10", "");
  const mpc::Task t = mpc::loadTask(p);
  std::filesystem::remove(p);
  EXPECT_DOUBLE_EQ(t.weights.terminal, 1.0);
  EXPECT_DOUBLE_EQ(mpc::loadTask(kPaper).weights.terminal, 10.0);
}

TEST(Task, TheFileCanAskForRk4) {
  const auto p = variant("dt: 0.01", "dt: 0.01\nintegrator: rk4");
  const mpc::Task t = mpc::loadTask(p);
  std::filesystem::remove(p);
  EXPECT_EQ(t.integrator, runtime::Integrator::RK4);
}

// The stated desired image positions are the projections of the points from the stated camera
// pose (the comment of the task file): recomputed here independently.
TEST(Task, DesiredImagePositionsAreProjectionsOfTheStatedCameraPose) {
  const mpc::Task t = mpc::loadTask(kPaper);
  const double th = 0.75;
  const Eigen::Vector3d c(0.25, -0.15, 1.40);
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = Eigen::Vector3d(0, -1, 0);
  R_WC.col(2) = Eigen::Vector3d(std::cos(th), 0, -std::sin(th));
  R_WC.col(1) = R_WC.col(2).cross(R_WC.col(0));
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p_C = R_WC.transpose() * (t.visual.points_W[i] - c);
    ASSERT_GT(p_C.z(), 0.1);
    const Eigen::Vector2d s(t.camera.cx + t.camera.fx * p_C.x() / p_C.z(), t.camera.cy + t.camera.fy * p_C.y() / p_C.z());
    EXPECT_NEAR((s - t.visual.desired_px[i]).norm(), 0.0, 0.1) << "point " << i;
  }
}

TEST(Task, ErrorsNameFileAndField) {
  EXPECT_NE(errorOf(variant("fx: 525", "fx: -1")).find("camera.fx: must be > 0"), std::string::npos);
  EXPECT_NE(errorOf(variant("width: 640", "width: 640.7")).find("camera.width: must be a whole number"), std::string::npos);
  EXPECT_NE(errorOf(variant("dt: 0.01", "dt: 0.01\nbogus: 1")).find("task.bogus: unknown field"), std::string::npos);
  EXPECT_NE(errorOf(variant("dt: 0.01", "dt: 0.01\nintegrator: rk2"))
                .find("task.integrator: unknown integrator 'rk2' (semi_implicit_euler or rk4)"),
            std::string::npos);
  EXPECT_NE(errorOf(variant("point: [0.40, -0.42, 0.75]", "point: [0.40, -0.42, 0.70]")).find("hand_contact.point"),
            std::string::npos);
  EXPECT_NE(errorOf(variant("up_axis: [0, 0, 1]", "up_axis: [0, 0, 0]")).find("hand_contact.up_axis"), std::string::npos);
  EXPECT_NE(errorOf(variant("arm_joints: [arm_right_1_joint,", "arm_joints: [[arm_right_1_joint],"))
                .find("hand_contact.arm_joints[0]: expected a joint name"),
            std::string::npos);
  const std::string misspelt = errorOf(variant("  arm_joints:", "  arm_joint:"));
  EXPECT_NE(misspelt.find("hand_contact.arm_joint: unknown field"), std::string::npos) << misspelt;
  const std::string no_arm = errorOf(variant("  arm_joints: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, "
                                             "arm_right_4_joint,\n               arm_right_5_joint, arm_right_6_joint, "
                                             "arm_right_7_joint]\n",
                                             ""));
  EXPECT_NE(no_arm.find("weights.arm_touchdown_velocity: needs the arm's joints in hand_contact.arm_joints"),
            std::string::npos)
      << no_arm;
  EXPECT_NE(errorOf(variant("duration: 1.2", "duration: 1.205")).find("phases[0].duration"), std::string::npos);
  EXPECT_NE(errorOf(variant("over: right_foot", "over: nose")).find("phases[0].com.over"), std::string::npos);
  EXPECT_NE(errorOf(variant("- [270.3, 302.5]", "- [270.3]")).find("visual_targets.desired_px[0]"),
            std::string::npos);
  const std::string missing = errorOf(variant("  control: 1.0e-3", "  ctrl: 1.0e-3"));
  EXPECT_NE(missing.find("weights.ctrl: unknown field"), std::string::npos) << missing;
  EXPECT_NE(missing.find(".test_variant_ErrorsNameFileAndField.yaml"), std::string::npos) << missing;
  EXPECT_NE(errorOf(variant("contact: left_foot", "contact: right_hand")).find("phases[1].swing.contact: 'right_hand'"),
            std::string::npos);
  EXPECT_NE(errorOf(variant("  com: 1.0e+4", "")).find("weights.com: missing"), std::string::npos);
  EXPECT_NE(errorOf(variant("  hand_force: 1.0e-3", "  hand_force: -1.0e-3")).find("weights.hand_force: must be >= 0"),
            std::string::npos);
  EXPECT_NE(errorOf("/nonexistent/task.yaml").find("/nonexistent/task.yaml: cannot open"), std::string::npos);
}
