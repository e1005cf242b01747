#pragma once
// Residuals on the centre of mass and on operational frames (world frame W, frame F).
#include <Eigen/Geometry>

#include "runtime/multibody/residual.hpp"

namespace runtime {

/// r = c - c_ref (3, m, world).  Rx = [Jcom, 0].
class ResidualCoM final : public Residual {
 public:
  explicit ResidualCoM(const Eigen::Vector3d& c_ref) : Residual("com", 3), ref_(c_ref) {}
  void setReference(const Eigen::Vector3d& c_ref) { ref_ = c_ref; }
  const Eigen::Vector3d& reference() const { return ref_; }
  Needs needs() const override { return {0u, true, false}; }
  Depends depends() const override { return Depends::Q; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  Eigen::Vector3d ref_;
};

/// A residual of one operational frame's placement (a function of q only).
class FrameResidual : public Residual {
 public:
  int frame() const { return frame_; }
  Needs needs() const override { return {1u << frame_, false, false}; }
  Depends depends() const override { return Depends::Q; }

 protected:
  FrameResidual(std::string type, int nr, int frame);  // throws std::invalid_argument on a bad index
  int frame_;
};

/// SE(3) placement of frame F against a reference (p_ref, R_ref), world:
///   r = [R_ref^T (p - p_ref) (m);  log3(R_ref^T R) (rad)]   (6)
/// i.e. the frame's position error in the reference's axes and the rotation vector of the
/// reference-to-frame rotation.  Rx = [[R_ref^T R J_lin], [Jlog3 J_ang]] (J: local Jacobian), 0.
class ResidualFramePlacement final : public FrameResidual {
 public:
  ResidualFramePlacement(int frame, const Eigen::Vector3d& p_ref, const Eigen::Matrix3d& R_ref);
  void setReference(const Eigen::Vector3d& p_ref, const Eigen::Matrix3d& R_ref);
  const Eigen::Vector3d& position() const { return p_ref_; }
  const Eigen::Matrix3d& rotation() const { return R_ref_; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  Eigen::Vector3d p_ref_;
  Eigen::Matrix3d R_ref_;
};

/// r = p - p_ref (3, m, world): frame position only (swing-foot or hand approach).
class ResidualFrameTranslation final : public FrameResidual {
 public:
  ResidualFrameTranslation(int frame, const Eigen::Vector3d& p_ref);
  void setReference(const Eigen::Vector3d& p_ref) { ref_ = p_ref; }
  const Eigen::Vector3d& reference() const { return ref_; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  Eigen::Vector3d ref_;
};

/// r = R a - a_ref (3, world): the direction of the frame's axis a (unit, in its own axes)
/// against a world direction a_ref, e.g. a gripper pointing down; rotations about a_ref are free.
/// Rx = [-R [a]x J_ang, 0] (J: local Jacobian).
class ResidualFrameAxis final : public FrameResidual {
 public:
  ResidualFrameAxis(int frame, const Eigen::Vector3d& axis_in_frame, const Eigen::Vector3d& axis_ref);
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  Eigen::Vector3d axis_, ref_;
};

/// r = J_F(q) v - nu_ref (6): the frame's spatial velocity [linear (m/s); angular (rad/s)] in its
/// own axes; nu_ref = 0 asks for a touch-down without velocity (put it on the node of the impact).
/// Needs FrameBinding::velocity_derivatives for the frame (the constructor throws otherwise).
class ResidualFrameVelocity final : public Residual {
 public:
  ResidualFrameVelocity(const RobotBinding& robot, int frame, const Eigen::Matrix<double, 6, 1>& nu_ref);
  void setReference(const Eigen::Matrix<double, 6, 1>& nu_ref) { ref_ = nu_ref; }
  const Eigen::Matrix<double, 6, 1>& reference() const { return ref_; }
  int frame() const { return frame_; }
  Needs needs() const override { return {1u << frame_, false, false, 1u << frame_}; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  int frame_;
  void (*dJw_dq_)(const double*, const double*, double*);
  Eigen::Matrix<double, 6, 1> ref_;
};

}  // namespace runtime
