#include "mpc/target_look.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "mpc/target_shift_fit.hpp"

namespace mpc {

TargetLook::TargetLook(const Task& task, std::shared_ptr<const runtime::RobotBinding> robot,
                       runtime::io::Controller& hold, double settle_s)
    : camera_(task.camera), robot_(std::move(robot)), hold_(hold), settle_s_(settle_s) {
  for (int i = 0; i < 4; ++i) pattern_W_.col(i) = task.visual.points_W[size_t(i)];
  camera_frame_ = robot_->frameIndex(camera_.frame);
  if (camera_frame_ < 0)
    throw std::runtime_error(fmt::format("{}: camera.frame '{}' is not an operational frame of robot '{}'",
                                         task.file.string(), camera_.frame, robot_->name));
  placements_.assign(12 * robot_->frames.size(), 0.0);
}

void TargetLook::reset(const runtime::io::MeasuredState& x0) {
  shift_sum_.setZero();
  fits_ = 0;
  hold_.reset(x0);
}

runtime::io::ReplanStatus TargetLook::replan(const runtime::io::MeasuredState& x,
                                             const runtime::io::ImageFeatures& features, runtime::io::Policy& out) {
  if (x.t >= settle_s_) {
    robot_->frame_placements(x.q.data(), placements_.data());
    const double* X = placements_.data() + 12 * camera_frame_;
    const Eigen::Vector3d shift0 = fits_ > 0 ? Eigen::Vector3d(shift_sum_ / fits_) : Eigen::Vector3d::Zero();
    const TargetShiftFit fit = fitTargetShift(camera_, Eigen::Map<const Eigen::Vector3d>(X),
                                              Eigen::Map<const Eigen::Matrix3d>(X + 3), pattern_W_, features, shift0);
    if (fit.ok && fit.points == 4) {
      shift_sum_ += fit.shift;
      ++fits_;
    }
  }
  return hold_.replan(x, features, out);
}

runtime::io::ReplanReport TargetLook::last_report() const {
  runtime::io::ReplanReport r = hold_.last_report();
  if (const auto s = targetShift()) r.target_shift = {s->x(), s->y(), s->z()};
  return r;
}

std::optional<Eigen::Vector3d> TargetLook::targetShift() const {
  if (fits_ == 0) return std::nullopt;
  return Eigen::Vector3d(shift_sum_ / fits_);
}

}  // namespace mpc
