#pragma once
// The per-node kinematics and dynamics quantities that cost residuals read. The action model
// fills it (calc: the values; calcDiff: the derivatives) and hands it, const, to every residual,
// so residuals never call kernels themselves and share one evaluation per node.
// Sized once for the largest contact set (nc_max); nc is the current set's row count.
#include <cstdint>

#include "runtime/multibody/robot_binding.hpp"
#include "runtime/types.hpp"

namespace runtime {

/// What a residual reads; the model computes the union over its costs.
struct Needs {
  std::uint32_t frames = 0;  // bit f: placement of frame f (calc) and its local Jacobian (calcDiff)
  bool com = false;          // com and Jcom
  bool forces = false;       // lambda (calc) and its derivatives (calcDiff)
  std::uint32_t jacobians_in_calc = 0;  // bit f: frame f's local Jacobian already in calc (velocities)
  Needs& operator|=(const Needs& o) {
    frames |= o.frames;
    jacobians_in_calc |= o.jacobians_in_calc;
    com = com || o.com;
    forces = forces || o.forces;
    return *this;
  }
};

struct MultibodyData {
  MultibodyData(const RobotBinding& robot, int nc_max);

  const RobotBinding* robot;
  int nq, nv, nu, nc_max;
  int nc = 0;                              // rows of the current contact set (0: none)
  const ContactSetBinding* contacts = nullptr;
  bool impulse = false;                    // lambda holds impulses (N s) instead of forces (N)

  // calc
  VectorXd tau;         // (nv) generalized force [0_nb; u]
  VectorXd a;           // (nv) acceleration (contact phase) or v+ (impulse node)
  VectorXd lambda;      // (nc_max), head(nc): contact forces in the contact frames
  VectorXd placements;  // (12 n_frames) world [p, R col-major] per frame
  Eigen::Vector3d com;  // world
  // calcDiff
  VectorXd jac_local;   // (6 nv n_frames) local frame Jacobians, frame f at 6 nv f (needed ones)
  VectorXd jcom;        // (3 nv)
  VectorXd da_dtau;     // (nv x nv) column-major (da/dq and da/dv go straight into the node's D)
  VectorXd dl_dq, dl_dv, dl_dtau;  // (nc x nv) each, column-major, capacity nc_max x nv

  Eigen::Map<const Eigen::Vector3d> framePosition(int f) const {
    return Eigen::Map<const Eigen::Vector3d>(placements.data() + 12 * f);
  }
  Eigen::Map<const Eigen::Matrix3d> frameRotation(int f) const {
    return Eigen::Map<const Eigen::Matrix3d>(placements.data() + 12 * f + 3);
  }
  ConstMatMap frameJacobian(int f) const { return ConstMatMap(jac_local.data() + 6 * nv * f, 6, nv); }
  ConstMatMap Jcom() const { return ConstMatMap(jcom.data(), 3, nv); }
  ConstVecMap forces() const { return ConstVecMap(lambda.data(), nc); }
  ConstMatMap dlambda_dq() const { return ConstMatMap(dl_dq.data(), nc, nv); }
  ConstMatMap dlambda_dv() const { return ConstMatMap(dl_dv.data(), nc, nv); }
  ConstMatMap dlambda_dtau() const { return ConstMatMap(dl_dtau.data(), nc, nv); }
  /// Row offset in lambda of the active contact on `frame` and its dimension; -1 / 0 if none.
  int contactRow(int frame, int* dim = nullptr) const;
};

}  // namespace runtime
