#include "runtime/multibody/residuals_state.hpp"

#include <stdexcept>

namespace runtime {

ResidualState::ResidualState(std::shared_ptr<const StateMultibody> state, const VectorXd& x_ref)
    : StateDifferenceResidual("state", state ? state->ndx() : 0), state_(std::move(state)) {
  if (!state_) throw std::invalid_argument("ResidualState: null state");
  if (state_->nv() > 64) throw std::invalid_argument("ResidualState: nv above 64");
  setReference(x_ref);
}

void ResidualState::setReference(ConstVecRef x_ref) {
  if (x_ref.size() != state_->nx())
    throw std::invalid_argument("ResidualState::setReference: size " + std::to_string(x_ref.size()) + ", expected " +
                                std::to_string(state_->nx()));
  x_ref_ = x_ref;
}

void ResidualState::calc(const MultibodyData&, ConstVecRef x, ConstVecRef, VecRef r) const {
  state_->difference(x_ref_, x, r);
}

void ResidualState::configurationJacobian(ConstVecRef x, double* J) const {
  double J0[64 * 64];
  state_->kernels().difference_jacobians(x_ref_.data(), x.data(), J0, J);
}

void ResidualState::calcDiff(const MultibodyData&, ConstVecRef x, ConstVecRef, MatRef Rx, MatRef Ru) const {
  // d(x (-) x_ref)/dx = blockdiag(d(q (-) q_ref)/dq, I)
  const int nv = state_->nv();
  double J[64 * 64];
  configurationJacobian(x, J);
  Rx.setZero();
  Rx.topLeftCorner(nv, nv) = Eigen::Map<const MatrixXd>(J, nv, nv);
  Rx.bottomRightCorner(nv, nv).diagonal().setOnes();
  Ru.setZero();
}

void ResidualState::baseJacobian(const MultibodyData&, ConstVecRef x, MatRef B) const {
  double J[64 * 64];
  configurationJacobian(x, J);
  B = Eigen::Map<const MatrixXd>(J, state_->nv(), state_->nv()).topLeftCorner(B.rows(), B.cols());
}

ResidualControl::ResidualControl(const VectorXd& u_ref)
    : SelectionResidual("control", static_cast<int>(u_ref.size())) {
  u_ref_ = u_ref;
}

void ResidualControl::setReference(ConstVecRef u_ref) {
  if (u_ref.size() != u_ref_.size()) throw std::invalid_argument("ResidualControl::setReference: size changed");
  u_ref_ = u_ref;
}

void ResidualControl::calc(const MultibodyData&, ConstVecRef, ConstVecRef u, VecRef r) const { r = u - u_ref_; }

void ResidualControl::calcDiff(const MultibodyData&, ConstVecRef, ConstVecRef, MatRef Rx, MatRef Ru) const {
  Rx.setZero();
  Ru.setIdentity();
}

ResidualJointPosition::ResidualJointPosition(const RobotBinding& robot)
    : SelectionResidual("joint_position", robot.nu), nq_(robot.nq), nv_(robot.nv), nqb_(robot.nqBase()), nb_(robot.nb()) {}

void ResidualJointPosition::calc(const MultibodyData&, ConstVecRef x, ConstVecRef, VecRef r) const {
  r = x.segment(nqb_, nr());
}

void ResidualJointPosition::calcDiff(const MultibodyData&, ConstVecRef, ConstVecRef, MatRef Rx, MatRef Ru) const {
  Rx.setZero();
  Rx.middleCols(nb_, nr()).diagonal().setOnes();
  Ru.setZero();
}

ResidualJointVelocity::ResidualJointVelocity(const RobotBinding& robot)
    : SelectionResidual("joint_velocity", robot.nu), nq_(robot.nq), nv_(robot.nv), nb_(robot.nb()) {}

void ResidualJointVelocity::calc(const MultibodyData&, ConstVecRef x, ConstVecRef, VecRef r) const {
  r = x.segment(nq_ + nb_, nr());
}

void ResidualJointVelocity::calcDiff(const MultibodyData&, ConstVecRef, ConstVecRef, MatRef Rx, MatRef Ru) const {
  Rx.setZero();
  Rx.middleCols(nv_ + nb_, nr()).diagonal().setOnes();
  Ru.setZero();
}

}  // namespace runtime
