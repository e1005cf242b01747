#include "sim/talos_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <tuple>
#include <sstream>
#include <stdexcept>

namespace sim::talos {
namespace {

template <class Members>
std::string member_frame(const Members& members, const std::string& contact) {
  for (const auto& m : members)
    if (m.name == contact) return robots::talos::frame_names[size_t(m.frame)];
  return "";
}

}  // namespace

// The paths are the build's (sim/CMakeLists.txt): defined for this file only, so that the other
// sources' compiles do not depend on where the checkout is.
std::string default_urdf_path() { return SIM_TALOS_URDF; }
std::string default_srdf_path() { return SIM_TALOS_SRDF; }
std::string default_collision_boxes_path() { return SIM_TALOS_BOXES; }

std::vector<std::string> joint_names() {
  return {robots::talos::joint_names.begin(), robots::talos::joint_names.end()};
}

Eigen::VectorXd srdf_posture(const Srdf& srdf, const std::string& state) {
  const auto it = srdf.postures.find(state);
  if (it == srdf.postures.end()) throw std::runtime_error(fmt::format("{}: no group_state '{}'", srdf.source, state));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  q[6] = 1.0;
  const auto names = joint_names();
  for (const auto& [joint, text] : it->second) {
    std::istringstream in(text);
    std::vector<double> vals;
    for (double x; in >> x;) vals.push_back(x);
    if (!in.eof() || vals.empty())
      throw std::runtime_error(fmt::format("{}: group_state '{}': joint '{}': bad value '{}'", srdf.source, state, joint, text));
    if (joint == "root_joint") {
      if (vals.size() != 7)
        throw std::runtime_error(fmt::format("{}: group_state '{}': root_joint needs 7 values (x y z qx qy qz qw)", srdf.source, state));
      for (int i = 0; i < 7; ++i) q[i] = vals[size_t(i)];
      q.segment<4>(3).normalize();
      continue;
    }
    const auto j = std::find(names.begin(), names.end(), joint);
    if (j == names.end()) continue;  // joints the reduced model does not have (grippers' mimics)
    if (vals.size() != 1)
      throw std::runtime_error(fmt::format("{}: group_state '{}': joint '{}' needs one value", srdf.source, state, joint));
    q[7 + (j - names.begin())] = vals[0];
  }
  return q;
}

double sole_height(const Eigen::VectorXd& q) {
  double X[12 * robots::talos::n_frames];
  robots::talos::frame_placements(q.data(), X);
  return std::min(X[12 * robots::talos::frame::left_sole_link + 2], X[12 * robots::talos::frame::right_sole_link + 2]);
}

int frame_index(const std::string& name) {
  const auto& names = robots::talos::frame_names;
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw std::runtime_error(fmt::format("the TALOS kernels have no operational frame '{}'", name));
  return int(it - names.begin());
}

std::string contact_frame(const std::string& contact) {
  std::string frame;
  std::apply([&](auto... set) {
    ((frame = frame.empty() ? member_frame(decltype(set)::contacts, contact) : frame), ...);
  }, robots::talos::contact_set::all{});
  if (frame.empty()) throw std::runtime_error(fmt::format("the TALOS kernels have no contact '{}'", contact));
  return frame;
}

Eigen::Vector3d point_in_frame(const std::string& point, const std::string& frame) {
  const int p = frame_index(point), f = frame_index(frame);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  q[6] = 1.0;
  double X[12 * robots::talos::n_frames];
  robots::talos::frame_placements(q.data(), X);
  const Eigen::Map<const Eigen::Matrix3d> R(X + 12 * f + 3);
  return R.transpose() * (Eigen::Map<const Eigen::Vector3d>(X + 12 * p) - Eigen::Map<const Eigen::Vector3d>(X + 12 * f));
}

}  // namespace sim::talos
