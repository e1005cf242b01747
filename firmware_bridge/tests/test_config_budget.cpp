// Config loading (URDF limits, clear errors) and the bus budget.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>
#include <unistd.h>

#include "firmware_bridge/bus_budget.hpp"
#include "talos_fixture.hpp"

using namespace fb;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
std::string write_tmp(const std::string& name, const std::string& text) {
  // Per-process names: ctest -j runs tests of this and other projects side by side in the same /tmp.
  const std::string p = ::testing::TempDir() + "fb_" + std::to_string(getpid()) + "_" + name;
  std::ofstream(p) << text;
  return p;
}
std::string error_of(const std::string& yaml) {
  try {
    load_config(write_tmp("bad.yaml", yaml), TALOS_URDF);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
int run(const std::string& cmd, std::string* out) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}
}  // namespace

TEST(Config, TalosMapsAll32RevoluteJointsWithUrdfLimits) {
  const BridgeConfig& c = test::talos_config();
  ASSERT_EQ(c.joints.size(), 32u);
  const JointConfig& knee = c.joints[size_t(c.joint_index("leg_right_4_joint"))];
  EXPECT_FLOAT_EQ(knee.limits.q_lower, 0.f);
  EXPECT_FLOAT_EQ(knee.limits.q_upper, 2.618f);
  EXPECT_FLOAT_EQ(knee.limits.v_max, 7.f);
  EXPECT_FLOAT_EQ(knee.limits.tau_max, 300.f);
  EXPECT_EQ(c.buses[size_t(knee.bus)].interface, "can4");
  EXPECT_EQ(knee.node_id, 4);
  const JointConfig& head = c.joints[size_t(c.joint_index("head_2_joint"))];
  EXPECT_FLOAT_EQ(head.limits.kp_max, 200.f);  // per-joint override
}

TEST(Config, ErrorsNameTheFileAndField) {
  const std::string base = slurp(FB_CONFIG);
  EXPECT_NE(error_of(std::regex_replace(base, std::regex("torso_2_joint: \\{node: 2\\}"), "torso_2_joint: {node: 1}"))
                .find("buses[0].joints.torso_2_joint.node"), std::string::npos);
  EXPECT_NE(error_of(std::regex_replace(base, std::regex("      head_1_joint.*\n"), "")).find("head_1_joint' of"),
            std::string::npos);
  EXPECT_NE(error_of(std::regex_replace(base, std::regex("mode: fd"), "mode: fdx")).find("buses[0].mode"),
            std::string::npos);
  EXPECT_NE(error_of(std::regex_replace(base, std::regex("rate_hz: 1000"), "rate_hz: fast")).find("'rate_hz'"),
            std::string::npos);
  EXPECT_NE(error_of(base + "\nbogus: 1\n").find("'bogus': unknown key"), std::string::npos);
  EXPECT_NE(error_of(std::regex_replace(base, std::regex("torso_1_joint: \\{node: 1\\}"),
                                        "torso_1_joint: {node: 1}\n      not_a_joint: {node: 9}"))
                .find("field 'buses[0].joints.not_a_joint': not a revolute joint"),
            std::string::npos);
  // A typo names the config's joint, not the URDF joint it left unmapped.
  const std::string typo = error_of(std::regex_replace(base, std::regex("torso_1_joint: \\{node: 1\\}"),
                                                       "torso_one_joint: {node: 1}"));
  EXPECT_NE(typo.find("'buses[0].joints.torso_one_joint': not a revolute joint"), std::string::npos) << typo;
  const std::string e = error_of(std::regex_replace(base, std::regex("node: 7"), "node: 64"));
  EXPECT_NE(e.find("bad.yaml: field 'buses[1].joints.arm_left_7_joint.node'"), std::string::npos) << e;
}

TEST(Budget, FrameBitsIncludeWorstCaseStuffing) {
  EXPECT_EQ(classic_frame_bits(8), 135);  // 111 bits + 24 stuff
  EXPECT_EQ(classic_frame_bits(0), 55);
  // CAN FD 64 bytes at 1/5 Mbit/s: 34 nominal bits + 677 data bits.
  EXPECT_NEAR(frame_time_s(BusMode::kFd, 64, 1e6, 5e6) * 1e6, 34 + 677 / 5.0, 1e-9);
  EXPECT_NEAR(frame_time_s(BusMode::kFd, 8, 1e6, 5e6) * 1e6, 34 + 112 / 5.0, 1e-9);
}

TEST(Budget, TalosWithinSeventyPercentOnEveryBus) {
  const auto b = compute_budget(test::talos_config());
  ASSERT_EQ(b.size(), 5u);
  for (const BusBudget& bb : b) {
    EXPECT_LE(bb.load, 0.70) << bb.interface;
    EXPECT_GT(bb.load, 0.40) << bb.interface;  // sanity: 6-7 joints at 1 kHz is real traffic
    EXPECT_EQ(bb.setpoint_frames_per_cycle, 1);
  }
}

TEST(Budget, CanBudgetToolPrintsAndRefuses) {
  const std::string tool = std::string(FB_BIN_DIR) + "/can_budget";
  std::string out;
  EXPECT_EQ(run(tool + " " + FB_CONFIG, &out), 0) << out;
  EXPECT_NE(out.find("within budget"), std::string::npos);
  EXPECT_NE(out.find("bus can1"), std::string::npos);
  // The same mapping on classic CAN is far over budget: refused with exit status 2.
  std::string classic = std::regex_replace(slurp(FB_CONFIG), std::regex("mode: fd"), "mode: classic");
  classic = std::regex_replace(classic, std::regex("    data_bitrate: 5000000\n"), "");
  out.clear();
  EXPECT_EQ(run(tool + " " + write_tmp("classic.yaml", classic), &out), 2) << out;
  EXPECT_NE(out.find("OVER BUDGET"), std::string::npos);
  out.clear();
  EXPECT_EQ(run(tool + " /nonexistent.yaml", &out), 1);
  EXPECT_NE(out.find("/nonexistent.yaml: cannot open file"), std::string::npos) << out;
}

TEST(Tools, FbBridgeFailsClearlyWithoutTheCanInterfaces) {
  const std::string tool = std::string(FB_BIN_DIR) + "/fb_bridge";
  std::string out;
  EXPECT_EQ(run(tool + " --help", &out), 0);
  EXPECT_NE(out.find("--config"), std::string::npos);
  out.clear();
  EXPECT_EQ(run(tool + " -c /nonexistent.yaml", &out), 1);
  EXPECT_NE(out.find("/nonexistent.yaml: cannot open file"), std::string::npos) << out;
  out.clear();
  // This host has no AF_CAN (a robot computer without can0..can4 fails the same way, naming can0).
  EXPECT_EQ(run(tool + " -c " + FB_CONFIG + " -d 0.01 --no-rt", &out), 1);
  EXPECT_NE(out.find("fb_bridge: cannot open can0: "), std::string::npos) << out;
}
