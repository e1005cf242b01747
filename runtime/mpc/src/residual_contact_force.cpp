#include "mpc/residual_contact_force.hpp"

namespace mpc {

void ResidualContactForce::calc(const runtime::MultibodyData& d, runtime::ConstVecRef, runtime::ConstVecRef,
                                runtime::VecRef r) const {
  const int row = d.contactRow(frame_);
  if (row < 0) r.setZero();
  else r = d.lambda.segment<3>(row);
}

void ResidualContactForce::calcDiff(const runtime::MultibodyData& d, runtime::ConstVecRef, runtime::ConstVecRef,
                                    runtime::MatRef Rx, runtime::MatRef Ru) const {
  const int row = d.contactRow(frame_);
  if (row < 0) {
    Rx.setZero();
    Ru.setZero();
    return;
  }
  const int nv = d.nv, nb = d.robot->nb();
  Rx.leftCols(nv) = d.dlambda_dq().middleRows(row, 3);
  Rx.rightCols(nv) = d.dlambda_dv().middleRows(row, 3);
  if (Ru.cols() > 0) Ru = d.dlambda_dtau().middleRows(row, 3).middleCols(nb, Ru.cols());
}

}  // namespace mpc
