// Rigid contacts: constraint Jacobians, acceleration residuals with Baumgarte stabilisation,
// contact-constrained forward dynamics (KKT by the Schur complement) and impulse dynamics.
//
// A 6D surface contact constrains the frame's spatial acceleration (local, [linear; angular]);
// a 3D point contact constrains its classical linear acceleration (local axes). Contact forces
// lambda act on the robot at the contact frame, in its local axes: M a + b = tau + J^T lambda.
// Baumgarte: J a + drift = -kd * velocity - kp * error, with error = R^T (p - p_ref) for the
// position and vee(R_ref^T R - R^T R_ref) / 2 for the orientation (it vanishes at the reference
// and is the rotation vector to first order).
#pragma once

#include <algorithm>
#include <vector>

#include "codegen/algorithms/dense.hpp"
#include "codegen/algorithms/dynamics.hpp"

namespace codegen {

// Per contact of a set: references laid out as [p (3), R (9, column-major) for 6D], consecutive.
inline int contact_reference_size(const RobotModel& model, const ContactSet& set) {
  int n = 0;
  for (int c : set.contacts) n += model.contacts[c].type == ContactType::Surface6D ? 12 : 3;
  return n;
}

// nc x nv constraint Jacobian, column-major.
template <class S>
void contact_jacobian(const RobotModel& model, const Kinematics<S>& k, const ContactSet& set, S* Jc) {
  const int nv = model.nv(), nc = model.contact_dim(set);
  std::vector<S> J(6 * nv);
  int row = 0;
  for (int ci : set.contacts) {
    const Contact& contact = model.contacts[ci];
    frame_jacobian(model, k, model.frames[contact.frame], ReferenceFrame::Local, J.data());
    for (int col = 0; col < nv; ++col)
      for (int r = 0; r < contact.dim(); ++r) Jc[row + r + nc * col] = J[r + 6 * col];
    row += contact.dim();
  }
}

// r = (constrained acceleration) + kd * velocity + kp * error, for kinematics k holding the
// velocity and the joint acceleration (no gravity). Zero when the contact dynamics holds.
template <class S>
void contact_acceleration_residual(const RobotModel& model, const Kinematics<S>& k, const ContactSet& set,
                                   const S& kp, const S& kd, const S* ref, S* r) {
  int row = 0;
  for (int ci : set.contacts) {
    const Contact& contact = model.contacts[ci];
    const Frame& f = model.frames[contact.frame];
    const SE3<S> oMf = frame_placement(f, k);
    const Motion<S> vel = frame_motion(f, k.v);
    const Motion<S> acc = frame_motion(f, k.a);
    const Vec3<S> p_ref{ref[0], ref[1], ref[2]};
    const Vec3<S> e_lin = mul_transpose(oMf.R, oMf.p - p_ref);
    if (contact.type == ContactType::Point3D) {
      const Vec3<S> a_lin = classical(acc, vel).lin;
      for (int i = 0; i < 3; ++i) r[row + i] = a_lin[i] + kd * vel.lin[i] + kp * e_lin[i];
      row += 3, ref += 3;
      continue;
    }
    Mat3<S> R_ref;
    for (int e = 0; e < 9; ++e) R_ref[3 * (e % 3) + e / 3] = ref[3 + e];  // column-major in
    const Mat3<S> E = mul(transpose(R_ref), oMf.R);  // R_ref^T R
    const Vec3<S> e_ang{(E[7] - E[5]) * 0.5, (E[2] - E[6]) * 0.5, (E[3] - E[1]) * 0.5};
    for (int i = 0; i < 3; ++i) {
      r[row + i] = acc.lin[i] + kd * vel.lin[i] + kp * e_lin[i];
      r[row + 3 + i] = acc.ang[i] + kd * vel.ang[i] + kp * e_ang[i];
    }
    row += 6, ref += 12;
  }
}

// Contact forces as external forces per slot (body frames), for RNEA: tau + J^T lambda.
template <class S>
std::vector<Force<S>> contact_forces_on_bodies(const RobotModel& model, const ContactSet& set, const S* lambda) {
  std::vector<Force<S>> f_ext(model.nj() + 1, zero_force<S>());
  int row = 0;
  for (int ci : set.contacts) {
    const Contact& contact = model.contacts[ci];
    const Frame& f = model.frames[contact.frame];
    Force<S> local = zero_force<S>();
    for (int i = 0; i < 3; ++i) local.f[i] = lambda[row + i];
    if (contact.type == ContactType::Surface6D)
      for (int i = 0; i < 3; ++i) local.n[i] = lambda[row + 3 + i];
    f_ext[f.body + 1] = f_ext[f.body + 1] + act(lift<S>(f.placement), local);
    row += contact.dim();
  }
  return f_ext;
}

// With M = L^T D L and Z = L^{-T} J^T (non-zero only on the contact bodies' ancestors), the
// Schur complement is J M^{-1} J^T = Z^T D^{-1} Z; returns Z (nv x nc) and its LDL^T factors.
template <class S>
void contact_schur(const RobotModel& model, const std::vector<S>& factors, const std::vector<S>& J, int nc,
                   std::vector<S>& Z, std::vector<S>& schur) {
  const int nv = model.nv();
  const std::vector<int> lambda = dof_parents(model);
  Z.assign(static_cast<std::size_t>(nv * nc), S(0.0));
  for (int c = 0; c < nc; ++c) {
    for (int r = 0; r < nv; ++r) Z[r + nv * c] = J[c + nc * r];
    ltdl_solve_transposed(lambda, factors.data(), Z.data() + nv * c);
  }
  schur.assign(static_cast<std::size_t>(nc * nc), S(0.0));
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j <= i; ++j) {
      S sum(0.0);
      for (int r = 0; r < nv; ++r) sum = sum + Z[r + nv * i] * Z[r + nv * j] / factors[r + nv * r];
      schur[i + nc * j] = sum;
      schur[j + nc * i] = sum;
    }
  dense_ldlt(nc, schur.data());
}

// x += M^{-1} J^T y = L^{-1} D^{-1} (Z y).
template <class S>
void add_constraint_response(const RobotModel& model, const std::vector<S>& factors, const std::vector<S>& Z, int nc,
                             const S* y, S* x) {
  const int nv = model.nv();
  std::vector<S> z(nv, S(0.0));
  for (int r = 0; r < nv; ++r)
    for (int c = 0; c < nc; ++c) z[r] = z[r] + Z[r + nv * c] * y[c];
  ltdl_solve_diagonal_and_lower(dof_parents(model), factors.data(), z.data());
  for (int r = 0; r < nv; ++r) x[r] = x[r] + z[r];
}

// Contact-constrained forward dynamics: a (nv) and lambda (nc); gains = {kp, kd}. `factors`
// (optional, nv x nv) receives the mass-matrix factors it used, as mass_factor gives them.
template <class S>
void contact_dynamics(const RobotModel& model, const ContactSet& set, const Config<S>& c, const S* v, const S* tau,
                      const S* gains, const S* ref, S* a, S* lambda, S* factors_out = nullptr) {
  const int nv = model.nv(), nc = model.contact_dim(set);
  const std::vector<S> factors = mass_factors(model, c);
  if (factors_out != nullptr) std::copy(factors.begin(), factors.end(), factors_out);
  forward_dynamics(model, c, factors, v, tau, a);  // unconstrained acceleration first
  std::vector<S> zero(nv, S(0.0)), J(static_cast<std::size_t>(nc * nv)), drift(nc);
  const Kinematics<S> k0 = forward_kinematics(model, c, v, zero.data(), Order::Acceleration);
  contact_jacobian(model, k0, set, J.data());
  contact_acceleration_residual(model, k0, set, gains[0], gains[1], ref, drift.data());
  std::vector<S> Z, schur;
  contact_schur(model, factors, J, nc, Z, schur);
  // lambda = -(J M^-1 J^T)^{-1} (drift + J a_free); a = a_free + M^-1 J^T lambda.
  for (int i = 0; i < nc; ++i) {
    S sum = drift[i];
    for (int r = 0; r < nv; ++r) sum = sum + J[i + nc * r] * a[r];
    lambda[i] = -sum;
  }
  dense_ldlt_solve(nc, schur.data(), lambda);
  add_constraint_response(model, factors, Z, nc, lambda, a);
}

// Impulse at contact creation: v_plus (nv) and impulses (nc) with J v_plus = -restitution J v.
template <class S>
void impulse_dynamics(const RobotModel& model, const ContactSet& set, const Config<S>& c, const S* v,
                      const S& restitution, S* v_plus, S* impulse) {
  const int nv = model.nv(), nc = model.contact_dim(set);
  const std::vector<S> factors = mass_factors(model, c);
  const Kinematics<S> k = forward_placements(model, c);
  std::vector<S> J(static_cast<std::size_t>(nc * nv));
  contact_jacobian(model, k, set, J.data());
  std::vector<S> Z, schur;
  contact_schur(model, factors, J, nc, Z, schur);
  // impulse = -(J M^-1 J^T)^{-1} (1 + e) J v; v_plus = v + M^-1 J^T impulse.
  for (int i = 0; i < nc; ++i) {
    S sum(0.0);
    for (int r = 0; r < nv; ++r) sum = sum + J[i + nc * r] * v[r];
    impulse[i] = -(sum * (restitution + 1.0));
  }
  dense_ldlt_solve(nc, schur.data(), impulse);
  for (int r = 0; r < nv; ++r) v_plus[r] = v[r];
  add_constraint_response(model, factors, Z, nc, impulse, v_plus);
}

}  // namespace codegen
