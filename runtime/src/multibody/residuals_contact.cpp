#include "runtime/multibody/residuals_contact.hpp"

#include <cmath>
#include <stdexcept>

namespace runtime {

namespace {
// [Rx Ru] rows of A lambda[row: row + A.cols()] (forces, or wrenches, in the contact frame).
template <class A>
void forceRows(const MultibodyData& d, int row, const A& Am, MatRef Rx, MatRef Ru) {
  const int nv = d.nv, nb = d.robot->nb(), n = static_cast<int>(Am.cols());
  Rx.leftCols(nv).noalias() = Am * d.dlambda_dq().middleRows(row, n);
  Rx.rightCols(nv).noalias() = Am * d.dlambda_dv().middleRows(row, n);
  if (Ru.cols() > 0) Ru.noalias() = Am * d.dlambda_dtau().middleRows(row, n).middleCols(nb, Ru.cols());
}

// The same for the linear force of the contact at `frame`; zero where the node's set lacks it.
template <class A>
void linearForceRows(const MultibodyData& d, int frame, const A& Am, MatRef Rx, MatRef Ru) {
  const int row = d.contactRow(frame);
  if (row < 0) {
    Rx.setZero();
    Ru.setZero();
    return;
  }
  forceRows(d, row, Am, Rx, Ru);
}

// r = A w for the wrench w of the 6D contact at `frame`, and its [Rx Ru]; zero without one.
template <class A>
void wrenchRows(const MultibodyData& d, int frame, const A& Am, VecRef r) {
  int dim = 0;
  const int row = d.contactRow(frame, &dim);
  if (row < 0 || dim != 6) r.setZero();
  else r.noalias() = Am * d.lambda.segment<6>(row);
}

template <class A>
void wrenchRowsDiff(const MultibodyData& d, int frame, const A& Am, MatRef Rx, MatRef Ru) {
  int dim = 0;
  const int row = d.contactRow(frame, &dim);
  if (row < 0 || dim != 6) {
    Rx.setZero();
    Ru.setZero();
    return;
  }
  forceRows(d, row, Am, Rx, Ru);
}
}  // namespace

void ResidualContactNormalForce::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  const int row = d.contactRow(frame_);
  r[0] = row < 0 ? 0.0 : d.lambda[row + 2];
}

void ResidualContactNormalForce::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx,
                                          MatRef Ru) const {
  linearForceRows(d, frame_, Eigen::RowVector3d(0, 0, 1), Rx, Ru);
}

void ResidualContactForce::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  const int row = d.contactRow(frame_);
  if (row < 0) r.setZero();
  else r = d.lambda.segment<3>(row) - reference_;
}

void ResidualContactForce::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx, MatRef Ru) const {
  linearForceRows(d, frame_, Eigen::Matrix3d::Identity(), Rx, Ru);
}

ResidualFrictionCone::ResidualFrictionCone(int frame, double mu, bool inner)
    : ContactForceResidual("friction_cone", 5, frame) {
  setFriction(mu, inner);
}

void ResidualFrictionCone::setFriction(double mu, bool inner) {
  if (!(mu > 0)) throw std::invalid_argument("ResidualFrictionCone: mu must be positive");
  mu_ = mu;
  mu_eff_ = inner ? mu / std::sqrt(2.0) : mu;
}

namespace {
Eigen::Matrix<double, 5, 3> coneMatrix(double m) {
  Eigen::Matrix<double, 5, 3> A;
  A << 1, 0, -m, -1, 0, -m, 0, 1, -m, 0, -1, -m, 0, 0, -1;
  return A;
}
}  // namespace

void ResidualFrictionCone::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  const int row = d.contactRow(frame_);
  if (row < 0) {
    r.setZero();
    return;
  }
  r.noalias() = coneMatrix(mu_eff_) * d.lambda.segment<3>(row);
}

void ResidualFrictionCone::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx, MatRef Ru) const {
  linearForceRows(d, frame_, coneMatrix(mu_eff_), Rx, Ru);
}

ResidualCenterOfPressure::ResidualCenterOfPressure(int frame, double half_length, double half_width)
    : ContactForceResidual("center_of_pressure", 4, frame) {
  if (!(half_length > 0) || !(half_width > 0))
    throw std::invalid_argument("ResidualCenterOfPressure: the support half sizes must be positive");
  // wrench [fx fy fz tx ty tz]
  A_ << 0, 0, -half_width, 1, 0, 0,  //
      0, 0, -half_width, -1, 0, 0,   //
      0, 0, -half_length, 0, 1, 0,   //
      0, 0, -half_length, 0, -1, 0;
}

void ResidualCenterOfPressure::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  wrenchRows(d, frame_, A_, r);
}

void ResidualCenterOfPressure::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx,
                                        MatRef Ru) const {
  wrenchRowsDiff(d, frame_, A_, Rx, Ru);
}

ResidualYawMoment::ResidualYawMoment(int frame, double half_length, double half_width, double mu)
    : ContactForceResidual("yaw_moment", 8, frame) {
  if (!(half_length > 0) || !(half_width > 0))
    throw std::invalid_argument("ResidualYawMoment: the support half sizes must be positive");
  if (!(mu > 0)) throw std::invalid_argument("ResidualYawMoment: mu must be positive");
  const double X = half_length, Y = half_width;
  int i = 0;
  for (const double sx : {1.0, -1.0})
    for (const double sy : {1.0, -1.0}) {
      // wrench [fx fy fz tx ty tz]: the lower bound's row, then the upper bound's
      A_.row(i++) << sx * Y, sy * X, -mu * (X + Y), -sx * mu, -sy * mu, -1;
      A_.row(i++) << sx * Y, sy * X, -mu * (X + Y), sx * mu, sy * mu, 1;
    }
}

void ResidualYawMoment::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  wrenchRows(d, frame_, A_, r);
}

void ResidualYawMoment::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx, MatRef Ru) const {
  wrenchRowsDiff(d, frame_, A_, Rx, Ru);
}

}  // namespace runtime
