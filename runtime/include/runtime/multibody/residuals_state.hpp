#pragma once
// Residuals on the state and the control (no kinematics needed).
#include <memory>

#include "runtime/multibody/residual.hpp"
#include "runtime/state_multibody.hpp"

namespace runtime {

/// r = x (-) x_ref (ndx = 2 nv): posture and velocity regularisation. Per-joint weights go in the
/// activation (weightedQuadratic over [base (6), joints, base velocity (6), joint velocities]).
class ResidualState final : public StateDifferenceResidual {
 public:
  ResidualState(std::shared_ptr<const StateMultibody> state, const VectorXd& x_ref);
  void setReference(ConstVecRef x_ref);  // (nx)
  const VectorXd& reference() const { return x_ref_; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;
  void baseJacobian(const MultibodyData& d, ConstVecRef x, MatRef B) const override;

 private:
  // d(q (-) q_ref)/dq (nv x nv) into J (64 x 64 storage)
  void configurationJacobian(ConstVecRef x, double* J) const;
  std::shared_ptr<const StateMultibody> state_;
  VectorXd x_ref_;
};

/// r = u - u_ref (nu): control regularisation; with Activation::barrier(-effort, effort) a
/// torque-limit penalty (BoxFDDP's box on u is the hard alternative).
class ResidualControl final : public SelectionResidual {
 public:
  explicit ResidualControl(const VectorXd& u_ref);
  void setReference(ConstVecRef u_ref);
  const VectorXd& reference() const { return u_ref_; }
  int firstColumn(int ndx) const override { return ndx; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  VectorXd u_ref_;
};

/// r = joint positions q[nq_base:] (nu; rad) — pair with Activation::barrier(lower, upper) for
/// joint position limits (RobotBinding::joint_lower / joint_upper, optionally shrunk by a margin).
class ResidualJointPosition final : public SelectionResidual {
 public:
  explicit ResidualJointPosition(const RobotBinding& robot);
  int firstColumn(int) const override { return nb_; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  int nq_, nv_, nqb_, nb_;
};

/// r = joint velocities v[nb:] (nu; rad/s) — with Activation::barrier(-limit, limit).
class ResidualJointVelocity final : public SelectionResidual {
 public:
  explicit ResidualJointVelocity(const RobotBinding& robot);
  int firstColumn(int) const override { return nv_ + nb_; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

 private:
  int nq_, nv_, nb_;
};

}  // namespace runtime
