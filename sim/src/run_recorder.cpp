#include "run_recorder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "sim/camera.hpp"
#include "sim/talos_model.hpp"

namespace sim::talos {

RunRecorder::RunRecorder(const Scenario& sc, const RobotDescription& robot, const std::vector<std::string>& joints,
                         const std::vector<Eigen::Vector3d>& points_W, RunLog& log)
    : sc_(sc),
      points_W_(points_W),
      cam_link_(robot.link(sc.camera_link)),
      hand_link_(robot.link(sc.hand_link)),
      hand_frame_(contact_frame(sc.hand_contact)),
      hand_point_(point_in_frame(hand_frame_, sc.hand_link)),
      hand_frame_index_(frame_index(hand_frame_)),
      sole_frame_index_{frame_index("left_sole_link"), frame_index("right_sole_link")},
      com_(3),
      com_ref_(3),
      Jcom_(3 * nv),
      placements_(12 * robots::talos::n_frames),
      placements_ref_(12 * robots::talos::n_frames) {
  log.columns = {"t",          "base_x",     "base_y",     "base_z",  "com_x",   "com_y",   "com_z",
                 "com_ref_x",  "com_ref_y",  "com_ref_z",  "hand_x",  "hand_y",  "hand_z",  "hand_ref_x",
                 "hand_ref_y", "hand_ref_z", "hand_fx",    "hand_fy", "hand_fz", "lfoot_fx", "lfoot_fy",
                 "lfoot_fz",   "rfoot_fx",   "rfoot_fy",   "rfoot_fz",
                 "plan_age",   "lsole_x",    "lsole_z",    "rsole_x", "rsole_z", "base_roll", "base_pitch",
                 "base_roll_ref", "base_pitch_ref", "hand_axis_x", "hand_axis_y", "hand_yaw", "hand_yaw_ref",
                 "table_clearance"};
  // The light head (the camera's pan and tilt): measured and the policy's.
  for (int j = 0; j < nj; ++j)
    if (joints[size_t(j)].rfind("head_", 0) == 0) {
      head_q_.push_back(nq - nj + j);
      std::string name = joints[size_t(j)];
      if (name.ends_with("_joint")) name.resize(name.size() - std::string_view("_joint").size());
      log.columns.push_back(name);
      log.columns.push_back(name + "_ref");
    }
  visual_error_column_ = log.columns.size();
  for (size_t i = 0; i < points_W_.size(); ++i) {
    log.columns.push_back(fmt::format("vis_err_{}", i));
    log.columns.push_back(fmt::format("seen_{}", i));
  }
}

Eigen::Isometry3d RunRecorder::camera_pose(const World& world) const {
  return world.body_pose(cam_link_.body) * cam_link_.X_body_link;
}

Eigen::Vector3d RunRecorder::hand_position(const World& world) const {
  return world.body_pose(hand_link_.body) * hand_link_.X_body_link * hand_point_;
}

void RunRecorder::record(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& q_ref, double plan_age,
                         const World& world, const RunOutcome& outcome, std::vector<double>& row) {
  robots::talos::center_of_mass(q.data(), com_.data(), Jcom_.data());
  robots::talos::center_of_mass(q_ref.data(), com_ref_.data(), Jcom_.data());
  robots::talos::frame_placements(q_ref.data(), placements_ref_.data());
  robots::talos::frame_placements(q.data(), placements_.data());
  const Eigen::Vector3d hand = hand_position(world);
  const Eigen::Isometry3d X_CW = camera_pose(world).inverse();
  size_t c = 0;
  row[c++] = t;
  for (int k = 0; k < 3; ++k) row[c++] = q[k];
  for (int k = 0; k < 3; ++k) row[c++] = com_[k];
  for (int k = 0; k < 3; ++k) row[c++] = com_ref_[k];
  for (int k = 0; k < 3; ++k) row[c++] = hand[k];
  for (int k = 0; k < 3; ++k) row[c++] = placements_ref_[12 * hand_frame_index_ + k];
  for (int k = 0; k < 3; ++k) row[c++] = outcome.hand_force()[k];
  for (int f = 0; f < 2; ++f)
    for (int k = 0; k < 3; ++k) row[c++] = outcome.foot_force(f)[k];
  row[c++] = plan_age;
  for (const int f : sole_frame_index_) {
    row[c++] = placements_[12 * f];
    row[c++] = placements_[12 * f + 2];
  }
  // The base's tilt, measured and the policy's: its y and x axes' world z components, roll and
  // pitch at small angles.
  for (const Eigen::VectorXd* qb : std::array<const Eigen::VectorXd*, 2>{&q, &q_ref}) {
    const Eigen::Quaterniond quat((*qb)[6], (*qb)[3], (*qb)[4], (*qb)[5]);
    const Eigen::Matrix3d R_base = quat.toRotationMatrix();
    row[c++] = R_base(2, 1);
    row[c++] = -R_base(2, 0);
  }
  // How the gripper turns on the table: its frame's z axis (up on the table) in the world, x and
  // y, and its heading (the frame's x axis about the world z), measured and the policy's.
  const Eigen::Map<const Eigen::Matrix3d> R_hand(placements_.data() + 12 * hand_frame_index_ + 3);
  const Eigen::Map<const Eigen::Matrix3d> R_hand_ref(placements_ref_.data() + 12 * hand_frame_index_ + 3);
  row[c++] = R_hand(0, 2);
  row[c++] = R_hand(1, 2);
  row[c++] = std::atan2(R_hand(1, 0), R_hand(0, 0));
  row[c++] = std::atan2(R_hand_ref(1, 0), R_hand_ref(0, 0));
  row[c++] = outcome.clearance();
  for (const int k : head_q_) {
    row[c++] = q[k];
    row[c++] = q_ref[k];
  }
  for (size_t p = 0; p < points_W_.size(); ++p) {
    bool seen = false;
    row[c++] = image_error_px(sc_.camera, X_CW, points_W_[p], sc_.desired_px[p], seen);
    row[c++] = seen ? 1.0 : 0.0;
  }
}

void RunRecorder::measure_end(const World& world, const RunLog& log, Metrics& m) const {
  const Eigen::Isometry3d X_CW = camera_pose(world).inverse();
  for (size_t p = 0; p < points_W_.size(); ++p) {
    bool seen = false;
    m.visual_error_px_final =
        std::max(m.visual_error_px_final, image_error_px(sc_.camera, X_CW, points_W_[p], sc_.desired_px[p], seen));
    m.points_seen_final += seen ? 1 : 0;
  }
  double se = 0.0;
  long ne = 0;
  for (const auto& row : log.rows) {
    if (row[0] < m.sim_time - 1.0) continue;
    for (size_t p = 0; p < points_W_.size(); ++p) {
      const double e = row[visual_error_column_ + 2 * p];
      se += e * e, ++ne;
    }
  }
  m.visual_error_px_rms_last_1s = ne ? std::sqrt(se / double(ne)) : 0.0;
  m.hand_position_error_m = (hand_position(world) - sc_.hand_target).norm();  // the shift moves the visual points only
}

}  // namespace sim::talos
