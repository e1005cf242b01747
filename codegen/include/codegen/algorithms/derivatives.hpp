// Exact partial derivatives by forward-mode differentiation of the algorithms, one tangent
// direction at a time. Configuration directions are tangent-space: the base moves by
// X_WB exp(delta) (as `integrate` does), so dp = R e_k and dR = R [e_k]x.
// Contact and impulse sensitivities then follow from the implicit function theorem on the
// KKT conditions (r1 = dynamics residual, r2 = constraint residual), as Pinocchio does.
#pragma once

#include <vector>

#include "codegen/algorithms/contact.hpp"
#include "codegen/algorithms/rnea_derivatives.hpp"
#include "codegen/dual.hpp"

namespace codegen {

template <class S> std::vector<Dual<S>> lift_dual(const S* x, int n) {
  std::vector<Dual<S>> r(n);
  for (int i = 0; i < n; ++i) r[i] = Dual<S>(x[i], S(0.0));
  return r;
}

// The configuration c with tangent direction `dof` seeded.
template <class S>
Config<Dual<S>> seed_config(const RobotModel& model, const Config<S>& c, int dof) {
  Config<Dual<S>> d;
  for (int e = 0; e < 9; ++e) d.base.R[e] = Dual<S>(c.base.R[e], S(0.0));
  for (int e = 0; e < 3; ++e) d.base.p[e] = Dual<S>(c.base.p[e], S(0.0));
  d.joints = lift_dual(c.joints.data(), model.nj());
  if (dof < 0) return d;
  if (dof < model.base_dofs()) {
    const Mat3<S>& R = c.base.R;
    if (dof < 3) {
      for (int r = 0; r < 3; ++r) d.base.p[r].d = R[3 * r + dof];
    } else {
      Vec3<S> e{S(0.0), S(0.0), S(0.0)};
      e[dof - 3] = S(1.0);
      const Mat3<S> dR = mul(R, skew(e));
      for (int k = 0; k < 9; ++k) d.base.R[k].d = dR[k];
    }
  } else {
    d.joints[dof - model.base_dofs()].d = S(1.0);
  }
  return d;
}

// J (rows x nv, column-major) = d f / d q and / or d f / d v, where
// f(const Config<Dual<S>>&, const Dual<S>* v, Dual<S>* out) writes `rows` outputs.
template <class S, class F>
void jacobians(const RobotModel& model, const Config<S>& c, const S* v, int rows, F&& f, S* Jq, S* Jv) {
  const int nv = model.nv();
  std::vector<Dual<S>> out(rows);
  for (int dof = 0; dof < nv; ++dof) {
    if (Jq != nullptr) {
      const Config<Dual<S>> cd = seed_config(model, c, dof);
      const std::vector<Dual<S>> vd = lift_dual(v, nv);
      f(cd, vd.data(), out.data());
      for (int r = 0; r < rows; ++r) Jq[r + rows * dof] = out[r].d;
    }
    if (Jv != nullptr) {
      const Config<Dual<S>> cd = seed_config(model, c, -1);
      std::vector<Dual<S>> vd = lift_dual(v, nv);
      vd[dof].d = S(1.0);
      f(cd, vd.data(), out.data());
      for (int r = 0; r < rows; ++r) Jv[r + rows * dof] = out[r].d;
    }
  }
}

// d tau / d q and d tau / d v by forward-mode differentiation of RNEA: nv passes, simple and
// independent of the analytic algorithm (rnea_derivatives.hpp), which it checks.
template <class S>
void rnea_derivatives_forward_mode(const RobotModel& model, const Config<S>& c, const S* v, const S* a, S* dtau_dq,
                                   S* dtau_dv) {
  const std::vector<Dual<S>> ad = lift_dual(a, model.nv());
  jacobians(model, c, v, model.nv(), [&](const Config<Dual<S>>& cd, const Dual<S>* vd, Dual<S>* tau) {
    rnea(model, cd, vd, ad.data(), tau);
  }, dtau_dq, dtau_dv);
}

// The contact-force part of the dynamics residual: d (J(q)^T lambda) / d q for fixed local
// forces lambda, from RNEA with only external forces (which returns -J^T lambda).
template <class S>
void contact_force_derivatives(const RobotModel& model, const ContactSet& set, const Config<S>& c, const S* lambda,
                               S* dJtl_dq) {
  const int nv = model.nv();
  const std::vector<S> zero_v(nv, S(0.0));
  const std::vector<Dual<S>> zero = lift_dual(zero_v.data(), nv);
  const std::vector<Dual<S>> ld = lift_dual(lambda, model.contact_dim(set));
  const std::vector<Force<Dual<S>>> f_ext = contact_forces_on_bodies(model, set, ld.data());
  jacobians(model, c, zero_v.data(), nv,
            [&](const Config<Dual<S>>& cd, const Dual<S>*, Dual<S>* out) {
              rnea(model, cd, zero.data(), zero.data(), out, false, &f_ext);
              for (int i = 0; i < nv; ++i) out[i] = -out[i];
            },
            dJtl_dq, static_cast<S*>(nullptr));
}

// Partials of the constraint residual r2 = acceleration + kd velocity + kp error (nc rows)
// at joint acceleration a, in q and v.
template <class S>
void contact_acceleration_derivatives(const RobotModel& model, const ContactSet& set, const Config<S>& c, const S* v,
                                      const S* a, const S* gains, const S* ref, S* dr2_dq, S* dr2_dv) {
  const std::vector<Dual<S>> ad = lift_dual(a, model.nv()), gd = lift_dual(gains, 2),
                             rd = lift_dual(ref, contact_reference_size(model, set));
  jacobians(model, c, v, model.contact_dim(set), [&](const Config<Dual<S>>& cd, const Dual<S>* vd, Dual<S>* r2) {
    const Kinematics<Dual<S>> k = forward_kinematics(model, cd, vd, ad.data(), Order::Acceleration);
    contact_acceleration_residual(model, k, set, gd[0], gd[1], rd.data(), r2);
  }, dr2_dq, dr2_dv);
}

// d (J(q) w) / d q: the constraint velocity's sensitivity to the configuration (impulses).
template <class S>
void contact_velocity_derivatives(const RobotModel& model, const ContactSet& set, const Config<S>& c, const S* w,
                                  S* dJw_dq) {
  jacobians(model, c, w, model.contact_dim(set), [&](const Config<Dual<S>>& cd, const Dual<S>* wd, Dual<S>* r2) {
    const Kinematics<Dual<S>> k = forward_kinematics(model, cd, wd, static_cast<const Dual<S>*>(nullptr), Order::Velocity);
    int row = 0;
    for (int ci : set.contacts) {
      const Contact& contact = model.contacts[ci];
      const Motion<Dual<S>> vel = frame_motion(model.frames[contact.frame], k.v);
      for (int i = 0; i < 3; ++i) r2[row + i] = vel.lin[i];
      if (contact.type == ContactType::Surface6D)
        for (int i = 0; i < 3; ++i) r2[row + 3 + i] = vel.ang[i];
      row += contact.dim();
    }
  }, dJw_dq, static_cast<S*>(nullptr));
}

// d (J_F(q) w) / d q for one operational frame (6 x nv, local axes, [linear; angular]): the
// sensitivity of the frame's velocity to the configuration (frame-velocity costs).
template <class S>
void frame_velocity_derivatives(const RobotModel& model, const Frame& frame, const Config<S>& c, const S* w,
                                S* dJw_dq) {
  jacobians(model, c, w, 6, [&](const Config<Dual<S>>& cd, const Dual<S>* wd, Dual<S>* r) {
    const Kinematics<Dual<S>> k = forward_kinematics(model, cd, wd, static_cast<const Dual<S>*>(nullptr), Order::Velocity);
    const Motion<Dual<S>> vel = frame_motion(frame, k.v);
    for (int i = 0; i < 3; ++i) {
      r[i] = vel.lin[i];
      r[3 + i] = vel.ang[i];
    }
  }, dJw_dq, static_cast<S*>(nullptr));
}

// Time derivative of a frame Jacobian along v: dJ/dt = sum_k dJ/dq_k v_k, one directional pass.
template <class S>
void frame_jacobian_time_variation(const RobotModel& model, const Config<S>& c, const S* v, const Frame& f,
                                   ReferenceFrame rf, S* dJ) {
  Config<Dual<S>> cd = seed_config(model, c, -1);
  if (model.free_flyer) {
    const Vec3<S> lin{v[0], v[1], v[2]}, ang{v[3], v[4], v[5]};
    const Vec3<S> dp = mul(c.base.R, lin);
    const Mat3<S> dR = mul(c.base.R, skew(ang));
    for (int r = 0; r < 3; ++r) cd.base.p[r].d = dp[r];
    for (int e = 0; e < 9; ++e) cd.base.R[e].d = dR[e];
  }
  for (int j = 0; j < model.nj(); ++j) cd.joints[j].d = v[model.base_dofs() + j];
  const Kinematics<Dual<S>> k = forward_placements(model, cd);
  std::vector<Dual<S>> J(6 * model.nv());
  frame_jacobian(model, k, f, rf, J.data());
  for (int e = 0; e < 6 * model.nv(); ++e) dJ[e] = J[e].d;
}

}  // namespace codegen
