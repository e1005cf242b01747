#pragma once
// What the multibody layer needs from a robot: dimensions, limits, frame names and the generated
// kernels as plain function pointers (the signatures of
// build/models/<robot>/include/robots/<robot>/kernels.hpp: raw double arrays, column-major).
// The runtime stays robot-independent; a few lines per robot fill this struct
// (runtime/talos/talos_binding.hpp for TALOS). Filled at set-up, immutable afterwards.
#include <string>
#include <vector>

#include "runtime/state_multibody.hpp"
#include "runtime/types.hpp"

namespace runtime {

/// One contact of a contact set: its operational frame and its dimension (6: surface, the
/// frame's spatial motion [linear; angular] in its local axes is constrained; 3: point, the
/// frame origin's classical linear motion in the frame's local axes).
struct ContactMember {
  std::string name;
  int frame = -1;  // index into RobotBinding::frames
  int dim = 6;     // 6 or 3
};

/// Kernels of one contact set (nc constraint rows; references n_ref = sum over contacts of
/// 12 for 6D [p, R col-major], 3 for 3D [p], world frame; gains [kp, kd]).
struct ContactSetBinding {
  std::string name;
  int nc = 0, n_ref = 0;
  std::vector<ContactMember> contacts;  // rows of lambda: contacts in order, dim rows each
  // a, lambda = contact-constrained forward dynamics; in: q, v, tau (nv), gains (2), ref
  void (*dynamics)(const double* q, const double* v, const double* tau, const double* gains, const double* ref,
                   double* a, double* lambda) = nullptr;
  // the same and da/dq, da/dv, da/dtau (nv x nv), dlambda/dq, dv, dtau (nc x nv)
  void (*dynamics_derivatives)(const double* q, const double* v, const double* tau, const double* gains,
                               const double* ref, double* a, double* lambda, double* da_dq, double* da_dv,
                               double* da_dtau, double* dl_dq, double* dl_dv, double* dl_dtau) = nullptr;
  // v+, impulses (nc) at contact creation; restitution (1)
  void (*impulse)(const double* q, const double* v, const double* restitution, double* v_plus,
                  double* impulse) = nullptr;
  // the same and dv+/dq, dv+/dv (nv x nv), dimpulse/dq, dimpulse/dv (nc x nv)
  void (*impulse_derivatives)(const double* q, const double* v, const double* restitution, double* v_plus,
                              double* impulse, double* dvp_dq, double* dvp_dv, double* di_dq,
                              double* di_dv) = nullptr;
  // J (nc x nv), the stacked constraint Jacobian in the contact frames
  void (*jacobian)(const double* q, double* J) = nullptr;
  // d(J(q) w)/dq (nc x nv) for a fixed w (nv)
  void (*velocity_derivatives)(const double* q, const double* w, double* dJw_dq) = nullptr;
};

/// An operational frame and its kernels.
struct FrameBinding {
  std::string name;
  // 6 x nv local Jacobian: the frame's spatial velocity [linear; angular] in its own axes
  void (*jacobian_local)(const double* q, double* J) = nullptr;
  // Optional: d(J_local(q) w)/dq (6 x nv) for a fixed w; needed by the frame-velocity residual.
  // nullptr if the robot's binding does not have it.
  void (*velocity_derivatives)(const double* q, const double* w, double* dJw_dq) = nullptr;
};

struct RobotBinding {
  std::string name;
  bool free_flyer = false;  // true: q = [p, quat xyzw, joints], v = [v_B, w_B (base frame), joints]
  int nq = 0, nv = 0;
  int nu = 0;  // actuated joints: nv - 6 with a free-flyer, nv for a fixed base; tau = [0; u]
  double total_mass = 0;
  std::vector<std::string> joint_names;       // (nu) coordinate order
  VectorXd joint_lower, joint_upper;          // (nu) rad or m
  VectorXd velocity_limit, effort_limit;      // (nu) rad/s, N m
  ConfigurationKernels configuration;         // integrate / difference (+ Jacobians)
  std::vector<FrameBinding> frames;           // operational frames, kernel order
  // world placements of every operational frame, [p (3), R (9, col-major)] each (12 n_frames)
  void (*frame_placements)(const double* q, double* placements) = nullptr;
  // centre of mass (world) and its 3 x nv Jacobian
  void (*center_of_mass)(const double* q, double* com, double* Jcom) = nullptr;
  // unconstrained forward dynamics and its derivatives (flight phases)
  void (*forward_dynamics)(const double* q, const double* v, const double* tau, double* a) = nullptr;
  void (*forward_dynamics_derivatives)(const double* q, const double* v, const double* tau, double* a,
                                       double* da_dq, double* da_dv, double* da_dtau) = nullptr;
  std::vector<ContactSetBinding> contact_sets;

  int nFrames() const { return static_cast<int>(frames.size()); }
  int nb() const { return free_flyer ? 6 : 0; }  // unactuated base dofs (first in v)
  int nqBase() const { return free_flyer ? 7 : 0; }
  /// Index of a frame / joint, -1 if absent.
  int frameIndex(const std::string& frame_name) const;
  int jointIndex(const std::string& joint_name) const;
  /// The contact set of that name, nullptr if absent.
  const ContactSetBinding* contactSet(const std::string& set_name) const;
  /// Throws std::invalid_argument naming the first missing kernel or inconsistent dimension.
  void validate() const;
};

}  // namespace runtime
