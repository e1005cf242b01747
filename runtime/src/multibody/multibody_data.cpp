#include "runtime/multibody/multibody_data.hpp"

namespace runtime {

MultibodyData::MultibodyData(const RobotBinding& r, int nc_max_)
    : robot(&r), nq(r.nq), nv(r.nv), nu(r.nu), nc_max(nc_max_) {
  tau = VectorXd::Zero(nv);
  a = VectorXd::Zero(nv);
  lambda = VectorXd::Zero(nc_max);
  placements = VectorXd::Zero(12 * r.nFrames());
  com.setZero();
  jac_local = VectorXd::Zero(6 * nv * r.nFrames());
  jcom = VectorXd::Zero(3 * nv);
  da_dtau = VectorXd::Zero(nv * nv);
  dl_dq = dl_dv = dl_dtau = VectorXd::Zero(nc_max * nv);
}

int MultibodyData::contactRow(int frame, int* dim) const {
  if (dim) *dim = 0;
  if (!contacts) return -1;
  int row = 0;
  for (const auto& c : contacts->contacts) {
    if (c.frame == frame) {
      if (dim) *dim = c.dim;
      return row;
    }
    row += c.dim;
  }
  return -1;
}

}  // namespace runtime
