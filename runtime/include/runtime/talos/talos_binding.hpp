#pragma once
// The TALOS binding: RobotBinding filled from the generated robots::talos kernels
// (build/models/talos/include/robots/talos/kernels.hpp). Library target runtime_talos.
#include <memory>
#include <string>

#include "runtime/multibody/robot_binding.hpp"
#include "runtime/state_multibody.hpp"

namespace runtime::talos {

/// Dimensions, limits, the 8 operational frames (left_sole_link, right_sole_link,
/// wrist_left_ft_tool_link, wrist_right_ft_tool_link, rgbd_rgb_optical_frame, base_link,
/// torso_2_link, right_gripper_tip), the 4 contact sets (feet_2x6d, right_foot_6d, left_foot_6d,
/// feet_2x6d_right_hand_3d); frame velocity derivatives for the two soles.
std::shared_ptr<const RobotBinding> makeBinding();
/// x = (q, v) over TALOS's configuration kernels (nx 77, ndx 76).
std::shared_ptr<const StateMultibody> makeState();

/// The half_sitting posture of talos.srdf with the base placed so that the soles are on z = 0
/// (identity base orientation, x = y = 0; the grippers, absent from the SRDF's half_sitting,
/// at 0): q (nq). Throws std::runtime_error as loadSrdfPosture.
Eigen::VectorXd halfSitting(const std::string& srdf_path);

}  // namespace runtime::talos
