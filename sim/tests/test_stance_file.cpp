// stance.json read back: the stance to the bit, errors that name the file and the field, and the
// planning task with the stance's targets and hand point (refused for another table).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "mpc/task.hpp"
#include "sim/scenario.hpp"
#include "sim/stance_file.hpp"

namespace {

const mpc::Task& paperTask() {
  static const mpc::Task task = mpc::loadTask(sim::task_path("paper", SIM_TALOS_TASK_DIR));
  return task;
}

std::string scratch(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("test_stance_file_" + name)).string();
}

// The message of what f throws (empty if nothing).
template <class F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

TEST(StanceFile, ReadsBackTheStanceItWroteToTheBit) {
  sim::talos::LookFirst lf;
  lf.fits = 15;
  lf.target_shift = Eigen::Vector3d(0.1 / 3, -1.0 / 7, 1e-7 / 3);  // no short decimal of any
  lf.choice.task = paperTask();
  lf.choice.task.hand_contact_W.head<2>() += Eigen::Vector2d(0.12, -0.08);  // 0.52, -0.5 rounded
  lf.choice.candidates.push_back({Eigen::Vector2d(0.12, -0.08), 318.5, true, 1.52});
  lf.choice.best = 0;
  const std::string path = scratch("round_trip.json");
  sim::talos::write_stance_json(path, sim::Scenario{}, lf);
  const sim::talos::Stance s = sim::talos::read_stance_json(path);
  EXPECT_EQ(s.target_shift, lf.target_shift);
  EXPECT_EQ(s.hand_point, lf.choice.task.hand_contact_W);
}

TEST(StanceFile, ABadStanceNamesTheFileAndTheField) {
  const std::string path = scratch("bad.json");
  writeText(path, R"({"target_shift_measured_m": [0, 0, 0], "hand_point_m": [0.5, -0.5]})");
  std::string what = errorOf([&] { sim::talos::read_stance_json(path); });
  EXPECT_NE(what.find(path), std::string::npos) << what;
  EXPECT_NE(what.find("hand_point_m: expected 3 finite numbers"), std::string::npos) << what;

  writeText(path, R"({"hand_point_m": [0.5, -0.5, 0.75]})");
  what = errorOf([&] { sim::talos::read_stance_json(path); });
  EXPECT_NE(what.find("target_shift_measured_m"), std::string::npos) << what;

  writeText(path, R"({"target_shift_measured_m": [0, "a", 0], "hand_point_m": [0.5, -0.5, 0.75]})");
  what = errorOf([&] { sim::talos::read_stance_json(path); });
  EXPECT_NE(what.find("target_shift_measured_m"), std::string::npos) << what;

  writeText(path, "{\"target_shift_measured_m\": [0, 0");
  what = errorOf([&] { sim::talos::read_stance_json(path); });
  EXPECT_EQ(what.rfind(path, 0), 0u) << what;  // not JSON: yaml-cpp's reason, after the path
}

TEST(StanceFile, TheTaskHasTheStancesTargetsAndHandPointOnItsTableOnly) {
  const mpc::Task& task = paperTask();
  const sim::talos::Stance stance{Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.52, -0.5, task.table.top_height)};
  const mpc::Task t = sim::talos::task_with_stance(task, stance, "stance.json");
  const mpc::Task shifted = mpc::withTargetsShifted(task, stance.target_shift);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(t.visual.points_W[i], shifted.visual.points_W[i]);
  EXPECT_EQ(t.hand_contact_W, stance.hand_point);

  sim::talos::Stance other_table = stance;
  other_table.hand_point.z() = 0.70;
  std::string what = errorOf([&] { sim::talos::task_with_stance(task, other_table, "stance.json"); });
  EXPECT_NE(what.find("stance.json: hand_point_m is at z = 0.7 m"), std::string::npos) << what;
  EXPECT_NE(what.find("another table"), std::string::npos) << what;

  sim::talos::Stance off_table = stance;
  off_table.hand_point.x() = 0.2;  // the table's near edge is at x = 0.34 m
  what = errorOf([&] { sim::talos::task_with_stance(task, off_table, "stance.json"); });
  EXPECT_NE(what.find("off the table"), std::string::npos) << what;
}
