#include "runtime/multibody/residuals_contact.hpp"

#include <cmath>
#include <stdexcept>

namespace runtime {

namespace {
// [Rx Ru] rows of A lambda[row: row + 3] (forces in the contact frame).
template <class A>
void forceRows(const MultibodyData& d, int row, const A& Am, MatRef Rx, MatRef Ru) {
  const int nv = d.nv, nb = d.robot->nb();
  Rx.leftCols(nv).noalias() = Am * d.dlambda_dq().middleRows(row, 3);
  Rx.rightCols(nv).noalias() = Am * d.dlambda_dv().middleRows(row, 3);
  if (Ru.cols() > 0) Ru.noalias() = Am * d.dlambda_dtau().middleRows(row, 3).middleCols(nb, Ru.cols());
}
}  // namespace

void ResidualContactNormalForce::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  const int row = d.contactRow(frame_);
  r[0] = row < 0 ? 0.0 : d.lambda[row + 2];
}

void ResidualContactNormalForce::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx,
                                          MatRef Ru) const {
  const int row = d.contactRow(frame_);
  if (row < 0) {
    Rx.setZero();
    Ru.setZero();
    return;
  }
  const Eigen::RowVector3d ez(0, 0, 1);
  forceRows(d, row, ez, Rx, Ru);
}

ResidualFrictionCone::ResidualFrictionCone(int frame, double mu, bool inner)
    : Residual("friction_cone", 5), frame_(frame) {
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
  const int row = d.contactRow(frame_);
  if (row < 0) {
    Rx.setZero();
    Ru.setZero();
    return;
  }
  forceRows(d, row, coneMatrix(mu_eff_), Rx, Ru);
}

}  // namespace runtime
