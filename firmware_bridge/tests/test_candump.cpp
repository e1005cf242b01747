// candump -L parsing and the fb_candump_decode tool on a log of real bridge traffic.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>

#include "firmware_bridge/bridge.hpp"
#include "firmware_bridge/candump.hpp"
#include "sim_devices.hpp"
#include "talos_fixture.hpp"

using namespace fb;

TEST(Candump, LinesRoundTrip) {
  CanFrame f;
  begin_group(f, 0, 7, 1234);
  group_slot(f, 2)[0] = 0xAB;
  const std::string line = format_candump_line(12.5, "can1", f);
  EXPECT_EQ(line.substr(0, 26), "(12.500000) can1 010##1000");
  LoggedFrame lf;
  std::string why;
  ASSERT_TRUE(parse_candump_line(line, lf, &why)) << why;
  EXPECT_EQ(lf.interface, "can1");
  EXPECT_DOUBLE_EQ(lf.t, 12.5);
  EXPECT_EQ(lf.frame.id, f.id);
  EXPECT_EQ(lf.frame.len, 32);
  EXPECT_EQ(lf.frame.flags, kFlagFd | kFlagBrs);
  EXPECT_EQ(0, std::memcmp(lf.frame.data, f.data, 32));
  ASSERT_TRUE(parse_candump_line("(1.0) can0 201#0102030405060708", lf, &why));
  EXPECT_EQ(lf.frame.len, 8);
  EXPECT_EQ(lf.frame.flags, 0);
  EXPECT_FALSE(parse_candump_line("(1.0) can0 201#01020", lf, &why));
  EXPECT_FALSE(parse_candump_line("can0 201#00", lf, &why));
  EXPECT_FALSE(parse_candump_line("(1.0) can0 201##1010203040506070809", lf, &why));  // 9 bytes: no FD length
}

TEST(Candump, DecoderToolTurnsBridgeTrafficIntoPerJointCsv) {
  const BridgeModel& m = test::talos_model();
  const BridgeConfig& cfg = test::talos_config();
  std::vector<JointLimits> lims = m.joint_limits();
  SyntheticTrajectory traj(lims, {});
  Bridge br(m, traj);
  std::array<test::SimBus, kMaxBuses> buses;
  for (int b = 0; b < m.n_buses; ++b) buses[size_t(b)].init(m, b);
  // Per-process names: ctest -j runs tests of this and other projects side by side in the same /tmp.
  const std::string base = ::testing::TempDir() + "fb_candump_" + std::to_string(getpid());
  const std::string log = base + "_bridge.log", csv = base + "_bridge.csv";
  std::ofstream lf(log);
  std::vector<std::vector<Setpoint>> sent;
  int64_t t = 0;
  for (int i = 0; i < 20; ++i) {
    t += 1'000'000;
    br.cycle(t);
    if (i == 3) br.request_enable(t);
    sent.emplace_back();
    for (int j = 0; j < m.n_joints; ++j) sent.back().push_back(br.sent(j));
    for (int b = 0; b < m.n_buses; ++b) {
      const std::string& ifc = cfg.buses[size_t(b)].interface;
      for (int k = 0; k < br.outbox().count[size_t(b)]; ++k) {
        const CanFrame& f = br.outbox().frames[size_t(b)][size_t(k)];
        lf << format_candump_line(double(t) * 1e-9, ifc, f) << "\n";
        buses[size_t(b)].on_host_frame(f, uint64_t(t / 1000), 1e-3f, [&](const CanFrame& r) {
          lf << format_candump_line(double(t) * 1e-9 + 1e-4, ifc, r) << "\n";
          br.on_frame(b, r, t + 100'000);
        });
      }
    }
    br.outbox().clear();
  }
  lf << "(9.0) can0 201#0102\n";  // malformed: feedback must have 8 bytes
  lf.close();
  std::string cmd = std::string(FB_BIN_DIR) + "/fb_candump_decode -c " + FB_CONFIG + " " + log + " -o " + csv + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  std::string out;
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = pclose(p);
  EXPECT_EQ(WEXITSTATUS(st), 3) << out;  // exit 3: the log had a malformed frame, reported with its line
  EXPECT_NE(out.find("bridge.log:"), std::string::npos) << out;
  EXPECT_NE(out.find("feedback must have 8 bytes"), std::string::npos) << out;

  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time,interface,joint,kind,q,v,tau,kp,kd,temperature,status,seq");
  std::map<std::string, int> rows;
  int checked = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::string> c;
    std::string cell;
    while (std::getline(ss, cell, ',')) c.push_back(cell);
    ASSERT_GE(c.size(), 4u) << line;
    ++rows[c[3]];
    if (c[3] == "setpoint") {
      const int j = cfg.joint_index(c[2]);
      ASSERT_GE(j, 0) << line;
      const int cyc = std::stoi(c[11]) - 1;  // seq of cycle i is i + 1
      const JointRanges& r = m.joints[size_t(j)].ranges;
      const Setpoint& sp = sent[size_t(cyc)][size_t(j)];
      EXPECT_NEAR(std::stod(c[4]), sp.q, 0.5 * r.q.step() + 1e-5) << line;
      EXPECT_NEAR(std::stod(c[5]), sp.v, 0.5 * r.v.step() + 1e-5) << line;
      EXPECT_NEAR(std::stod(c[6]), sp.tau_ff, 0.5 * r.tau.step() + 1e-3) << line;
      EXPECT_NEAR(std::stod(c[7]), sp.kp, 0.5 * r.kp.step() + 1e-3) << line;
      EXPECT_NEAR(std::stod(c[8]), sp.kd, 0.5 * r.kd.step() + 1e-3) << line;
      ++checked;
    }
  }
  EXPECT_EQ(rows["setpoint"], 20 * 32);
  EXPECT_EQ(rows["feedback"], 20 * 32);
  EXPECT_EQ(checked, 640);
  std::remove(log.c_str());
  std::remove(csv.c_str());
}
