#pragma once
// The stance planner's look: before the motion is planned, a holding controller keeps the robot
// standing with its head down, where the camera sees the four target points wherever they are
// (all of the scenarios' placements, docs/sim.md), and each frame that sees all four fixes the
// targets' shift from the task's points (fitTargetShift, the camera from the measured state's
// kinematics). The mean of those fits is what the plan is then made for: a whole plan on the
// measured targets gives the hand point and step that fit them (mpc::chooseHandPoint), where a
// plan made for the task's points and corrected on the way ended 2 to 4 px off for targets
// 10 cm away (docs/journal/sim.md, twenty-seventh session).
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "mpc/task.hpp"
#include "runtime/io/controller.hpp"
#include "runtime/multibody/robot_binding.hpp"

namespace mpc {

class TargetLook final : public runtime::io::Controller {
 public:
  /// hold makes the policies (e.g. joint PD to a posture with the head pitched down); frames from
  /// settle_s on (the head at rest) are fitted. Throws std::runtime_error naming the task file if
  /// robot has no frame task.camera.frame.
  TargetLook(const Task& task, std::shared_ptr<const runtime::RobotBinding> robot, runtime::io::Controller& hold,
             double settle_s);

  const char* name() const noexcept override { return "look"; }
  runtime::io::Policy make_policy() const override { return hold_.make_policy(); }
  void reset(const runtime::io::MeasuredState& x0) override;
  runtime::io::ReplanStatus replan(const runtime::io::MeasuredState& x, const runtime::io::ImageFeatures& features,
                                   runtime::io::Policy& out) override;
  runtime::io::ReplanReport last_report() const override;

  int fits() const { return fits_; }  // frames fitted with all four points seen
  /// The mean of the fits (m, world, from the task's points); none without a fit.
  std::optional<Eigen::Vector3d> targetShift() const;

 private:
  const CameraSpec camera_;
  Eigen::Matrix<double, 3, 4> pattern_W_;
  std::shared_ptr<const runtime::RobotBinding> robot_;
  int camera_frame_ = -1;
  runtime::io::Controller& hold_;
  double settle_s_ = 0;
  std::vector<double> placements_;  // every frame's [p, R], sized at construction
  Eigen::Vector3d shift_sum_ = Eigen::Vector3d::Zero();
  int fits_ = 0;
};

}  // namespace mpc
