#pragma once
// Residuals on the contact forces lambda of the node's dynamics (contact phases: N, impulse
// nodes: N s), read with their derivatives dlambda/d(q, v, tau) from MultibodyData. A contact is
// named by its frame; the term is zero (r = 0, Rx = Ru = 0) at nodes whose contact set does not
// contain it, so one stack can serve every phase.
// Forces are expressed in the contact frame's axes (codegen convention: z is the surface
// normal for the feet), acting on the robot.
#include "runtime/multibody/residual.hpp"

namespace runtime {

/// A residual of one contact's force, the contact named by its frame.
class ContactForceResidual : public Residual {
 public:
  int frame() const { return frame_; }
  Needs needs() const override { return {0u, false, true}; }

 protected:
  ContactForceResidual(std::string type, int nr, int frame) : Residual(std::move(type), nr), frame_(frame) {}
  int frame_;
};

/// r = f_z (1): pair with Activation::barrier(f_min, +inf) for a unilateral normal force.
class ResidualContactNormalForce final : public ContactForceResidual {
 public:
  explicit ResidualContactNormalForce(int frame) : ContactForceResidual("contact_normal_force", 1, frame) {}
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;
};

/// r = f - f_ref, the contact's linear force f (3; N, or N s on impulse nodes, where it measures
/// the approach velocity the contact stops: the touch-down impulse) about a reference.
class ResidualContactForce final : public ContactForceResidual {
 public:
  explicit ResidualContactForce(int frame, const Eigen::Vector3d& reference = Eigen::Vector3d::Zero())
      : ContactForceResidual("contact_force", 3, frame), reference_(reference) {}
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  Eigen::Vector3d reference_;
};

/// Linearised friction cone, mu (default 0.7): r = A f (5), rows
///   f_x - mu' f_z,  -f_x - mu' f_z,  f_y - mu' f_z,  -f_y - mu' f_z,  -f_z
/// with mu' = mu / sqrt(2) (inner pyramid) or mu (outer). Pair with
/// Activation::barrier(-inf, 0) (every row <= 0 inside the cone).
class ResidualFrictionCone final : public ContactForceResidual {
 public:
  static constexpr double kDefaultMu = 0.7;
  explicit ResidualFrictionCone(int frame, double mu = kDefaultMu, bool inner = true);
  void setFriction(double mu, bool inner = true);
  double mu() const { return mu_; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  double mu_, mu_eff_;
};

/// Centre of pressure of a 6D contact inside a rectangle of half sizes (X, Y) about the contact
/// frame's origin, in its x-y plane: with the wrench [f; tau] in the contact frame, r = A w (4),
/// rows  tau_x - Y f_z,  -tau_x - Y f_z,  tau_y - X f_z,  -tau_y - X f_z. Pair with
/// Activation::barrier(-inf, 0): every row <= 0 keeps the foot from tipping over an edge (a
/// rigid 6D contact model can pull the ground; the real sole rolls). Zero where the frame has no
/// 6D contact.
class ResidualCenterOfPressure final : public ContactForceResidual {
 public:
  ResidualCenterOfPressure(int frame, double half_length, double half_width);
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  Eigen::Matrix<double, 4, 6> A_;
};

/// Yaw moment of a 6D contact within what the friction of a rectangular sole of half sizes (X, Y)
/// can hold (Caron, Pham, Nakamura, ICRA 2015: the contact wrench cone of a rectangle whose
/// corners each bear |f_x|, |f_y| <= mu f_z). With the wrench [f; tau] in the contact frame,
///   tau_z >= -mu (X + Y) f_z + |Y f_x - mu tau_x| + |X f_y - mu tau_y|
///   tau_z <=  mu (X + Y) f_z - |Y f_x + mu tau_x| - |X f_y + mu tau_y|
/// as r = A w (8), one row per sign of each absolute value. Pair with Activation::barrier(-inf, 0).
/// A CoP near a corner leaves the sole little yaw to hold: the rigid model's contact takes any
/// moment, the real sole turns about that corner. Zero where the frame has no 6D contact.
class ResidualYawMoment final : public ContactForceResidual {
 public:
  ResidualYawMoment(int frame, double half_length, double half_width, double mu);
  const Eigen::Matrix<double, 8, 6>& rows() const { return A_; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  Eigen::Matrix<double, 8, 6> A_;
};

}  // namespace runtime
