// SRDF postures (half_sitting from talos.srdf, errors naming the file and the element), the
// TALOS standing configuration and the activations.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "runtime/multibody/activation.hpp"
#include "runtime/multibody/srdf_posture.hpp"
#include "talos_fixture.hpp"

using namespace runtime;

namespace {
std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}
std::string errorOf(const std::string& path, const std::string& state, const std::vector<std::string>& joints) {
  try {
    loadSrdfPosture(path, state, joints);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Srdf, HalfSittingStandsOnTheSoles) {
  const rt_talos::Talos t;
  // values of talos.srdf's half_sitting
  EXPECT_DOUBLE_EQ(t.q0[7 + t.robot->jointIndex("leg_left_4_joint")], 0.859395);
  EXPECT_DOUBLE_EQ(t.q0[7 + t.robot->jointIndex("arm_right_2_joint")], -0.173046);
  EXPECT_DOUBLE_EQ(t.q0[7 + t.robot->jointIndex("gripper_left_joint")], 0.0);
  VectorXd X(12 * t.robot->nFrames());
  t.robot->frame_placements(t.q0.data(), X.data());
  for (const char* f : {"left_sole_link", "right_sole_link"}) {
    EXPECT_NEAR(X[12 * t.frame(f) + 2], 0.0, 1e-4) << f;                       // on the ground
    EXPECT_NEAR(X[12 * t.frame(f) + 3 + 8], 1.0, 1e-4) << f;                   // level: R_zz = 1
  }
  // the SRDF's own root_joint height (1.01927 m) is an independent check of the kinematics
  EXPECT_NEAR(t.q0[2], 1.01927, 5e-3);
}

TEST(Srdf, ErrorsNameTheFileAndTheElement) {
  const std::string good = writeTemp("ok.srdf",
      "<robot name='r'><group_state name='pose' group='all'><joint name='a' value='0.5'/>"
      "<joint name='b' value='x1'/></group_state></robot>");
  EXPECT_DOUBLE_EQ(loadSrdfPosture(good, "pose", {"a"})[0], 0.5);
  std::string e = errorOf(good, "pose", {"a", "c"});
  EXPECT_NE(e.find(good), std::string::npos) << e;
  EXPECT_NE(e.find("joint \"c\": missing"), std::string::npos) << e;
  e = errorOf(good, "pose", {"b"});
  EXPECT_NE(e.find("not a number"), std::string::npos) << e;
  e = errorOf(good, "other", {"a"});
  EXPECT_NE(e.find("group_state name=\"other\""), std::string::npos) << e;
  e = errorOf(writeTemp("bad.srdf", "<robot><group_state"), "pose", {"a"});
  EXPECT_NE(e.find("cannot parse"), std::string::npos) << e;
  e = errorOf("/nonexistent/x.srdf", "pose", {"a"});
  EXPECT_NE(e.find("/nonexistent/x.srdf"), std::string::npos) << e;
}

TEST(Activation, BarrierAndQuadraticDerivatives) {
  const Activation q = Activation::weightedQuadratic((VectorXd(3) << 1, 2, 3).finished());
  const Activation b = Activation::barrier((VectorXd(3) << -1, -1, 0).finished(), (VectorXd(3) << 1, 1, 1e9).finished(),
                                           (VectorXd(3) << 2, 1, 1).finished());
  const VectorXd r = (VectorXd(3) << 1.5, -0.5, -2).finished();
  VectorXd Ar(3), Arr(3);
  EXPECT_DOUBLE_EQ(q.derivatives(r, Ar, Arr), 0.5 * (2.25 + 2 * 0.25 + 3 * 4));
  EXPECT_DOUBLE_EQ(Ar[2], -6);
  EXPECT_DOUBLE_EQ(b.derivatives(r, Ar, Arr), 0.5 * (2 * 0.25 + 4));
  EXPECT_DOUBLE_EQ(Ar[0], 1.0);   // 2 * (1.5 - 1)
  EXPECT_DOUBLE_EQ(Ar[1], 0.0);   // inside
  EXPECT_DOUBLE_EQ(Ar[2], -2.0);  // below 0
  EXPECT_DOUBLE_EQ(Arr[1], 0.0);
  EXPECT_DOUBLE_EQ(b.value(r), 0.5 * (2 * 0.25 + 4));
}
