#include "runtime/multibody/residuals_frame.hpp"

#include <stdexcept>

#include "so3.hpp"

namespace runtime {

void ResidualCoM::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const { r = d.com - ref_; }

void ResidualCoM::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx, MatRef Ru) const {
  Rx.leftCols(d.nv) = d.Jcom();
  Rx.rightCols(d.nv).setZero();
  Ru.setZero();
}

FrameResidual::FrameResidual(std::string type, int nr, int frame) : Residual(std::move(type), nr), frame_(frame) {
  if (frame < 0 || frame >= 32) throw std::invalid_argument("residual " + this->type() + ": bad frame index");
}

ResidualFramePlacement::ResidualFramePlacement(int frame, const Eigen::Vector3d& p_ref, const Eigen::Matrix3d& R_ref)
    : FrameResidual("frame_placement", 6, frame) {
  setReference(p_ref, R_ref);
}

void ResidualFramePlacement::setReference(const Eigen::Vector3d& p_ref, const Eigen::Matrix3d& R_ref) {
  p_ref_ = p_ref;
  R_ref_ = R_ref;
}

void ResidualFramePlacement::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  r.head<3>() = R_ref_.transpose() * (d.framePosition(frame_) - p_ref_);
  r.tail<3>() = so3::log3(R_ref_.transpose() * d.frameRotation(frame_));
}

void ResidualFramePlacement::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx,
                                      MatRef Ru) const {
  // dp_W = R J_lin dq; d(R_ref^T R) = (R_ref^T R) [J_ang dq]^ (a right perturbation)
  const Eigen::Matrix3d Rrel = R_ref_.transpose() * d.frameRotation(frame_);
  const Eigen::Matrix3d Jl = so3::Jlog3(so3::log3(Rrel));
  const auto J = d.frameJacobian(frame_);
  Rx.topLeftCorner(3, d.nv).noalias() = Rrel * J.topRows(3);
  Rx.bottomLeftCorner(3, d.nv).noalias() = Jl * J.bottomRows(3);
  Rx.rightCols(d.nv).setZero();
  Ru.setZero();
}

ResidualFrameTranslation::ResidualFrameTranslation(int frame, const Eigen::Vector3d& p_ref)
    : FrameResidual("frame_translation", 3, frame), ref_(p_ref) {}

void ResidualFrameTranslation::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  r = d.framePosition(frame_) - ref_;
}

void ResidualFrameTranslation::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx,
                                        MatRef Ru) const {
  Rx.leftCols(d.nv).noalias() = d.frameRotation(frame_) * d.frameJacobian(frame_).topRows(3);
  Rx.rightCols(d.nv).setZero();
  Ru.setZero();
}

ResidualFrameAxis::ResidualFrameAxis(int frame, const Eigen::Vector3d& axis_in_frame, const Eigen::Vector3d& axis_ref)
    : FrameResidual("frame_axis", 3, frame), axis_(axis_in_frame.normalized()), ref_(axis_ref.normalized()) {
  if (!(axis_in_frame.norm() > 0) || !(axis_ref.norm() > 0))
    throw std::invalid_argument("ResidualFrameAxis: the axes must be non-zero");
}

void ResidualFrameAxis::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  r = d.frameRotation(frame_) * axis_ - ref_;
}

void ResidualFrameAxis::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx, MatRef Ru) const {
  // d(R a) = R [w]x a dt = -R [a]x w dt, w the frame's angular velocity in its own axes.
  const Eigen::Matrix3d M = -d.frameRotation(frame_) * so3::skew(axis_);
  Rx.leftCols(d.nv).noalias() = M * d.frameJacobian(frame_).bottomRows(3);
  Rx.rightCols(d.nv).setZero();
  Ru.setZero();
}

ResidualFrameVelocity::ResidualFrameVelocity(const RobotBinding& robot, int frame,
                                             const Eigen::Matrix<double, 6, 1>& nu_ref)
    : Residual("frame_velocity", 6), frame_(frame), dJw_dq_(nullptr), ref_(nu_ref) {
  if (frame < 0 || frame >= robot.nFrames()) throw std::invalid_argument("ResidualFrameVelocity: bad frame index");
  dJw_dq_ = robot.frames[frame].velocity_derivatives;
  if (!dJw_dq_)
    throw std::invalid_argument("ResidualFrameVelocity: robot '" + robot.name + "' has no velocity derivatives for frame '" +
                                robot.frames[frame].name + "'");
  if (robot.nv > 64) throw std::invalid_argument("ResidualFrameVelocity: nv above 64");
}

void ResidualFrameVelocity::calc(const MultibodyData& d, ConstVecRef x, ConstVecRef, VecRef r) const {
  r.noalias() = d.frameJacobian(frame_) * x.segment(d.nq, d.nv);
  r -= ref_;
}

void ResidualFrameVelocity::calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef, MatRef Rx,
                                     MatRef Ru) const {
  double buf[6 * 64];
  dJw_dq_(x.data(), x.data() + d.nq, buf);
  Rx.leftCols(d.nv) = Eigen::Map<const MatrixXd>(buf, 6, d.nv);
  Rx.rightCols(d.nv) = d.frameJacobian(frame_);
  Ru.setZero();
}

}  // namespace runtime
