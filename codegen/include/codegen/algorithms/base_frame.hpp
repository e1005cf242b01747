// Dynamics in the base frame at this instant, shared by rnea_derivatives and the right-hand
// sides of forward_dynamics_derivatives: one forward pass for the (q, v) quantities, then the
// mass matrix from its composite inertias, the bias forces and the forces at any a.
//
// Every quantity is covariant, so the frame is free: in the base frame the base's six axes are
// unit vectors (their dot and cross products reduce to picking components), the bodies'
// placements start from the identity and the base position drops out; only gravity needs
// rotating into it.
#pragma once

#include <vector>

#include "codegen/algorithms/dynamics.hpp"

namespace codegen {

// d/dt of a rigid body's world inertia for world spatial velocity v = (v_o, w): an inertia
// with zero mass, first moment m v_o + w x h and rotational part [w] I - I [w] + 2 (h.v_o) 1
// - v_o h^T - h v_o^T.
template <class S>
Inertia<S> inertia_rate(const Inertia<S>& Y, const Motion<S>& v) {
  Inertia<S> r{S(0.0), scale(Y.m, v.lin) + cross(v.ang, Y.h), {}};
  // [w] I - I [w] = [w] I + ([w] I)^T is symmetric: the upper triangle is computed and mirrored.
  const Mat3<S> WI = mul(skew(v.ang), Y.I);
  const S hv = dot(Y.h, v.lin) * 2.0;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j)
      r.I[3 * i + j] = r.I[3 * j + i] =
          WI[3 * i + j] + WI[3 * j + i] + (i == j ? hv : S(0.0)) - v.lin[i] * Y.h[j] - Y.h[i] * v.lin[j];
  return r;
}

template <class S> Inertia<S> zero_inertia() {
  Inertia<S> Y{S(0.0), {S(0.0), S(0.0), S(0.0)}, {}};
  for (auto& e : Y.I) e = S(0.0);
  return Y;
}

// A body's constant inertia Y (about its origin) placed by X, taken about its centre of mass:
// I = R I_c R^T + m (|c|^2 1 - c c^T) with c = R c_body + p and the constant I_c, which takes
// fewer operations than act's general shift.
template <class S>
Inertia<S> placed_inertia(const SE3<S>& X, const Inertia<double>& Y) {
  if (Y.m == 0.0) return act(X, lift<S>(Y));
  const Vec3<double> c_body = scale(1.0 / Y.m, Y.h);
  Mat3<double> Ic = Y.I;  // I_c = I_o - m (|c|^2 1 - c c^T)
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Ic[3 * i + j] -= Y.m * ((i == j ? dot(c_body, c_body) : 0.0) - c_body[i] * c_body[j]);
  Mat3<S> Ic_s;
  for (int e = 0; e < 9; ++e) Ic_s[e] = S(Ic[e]);
  const Vec3<S> c = mul(X.R, Vec3<S>{S(c_body[0]), S(c_body[1]), S(c_body[2])}) + X.p;
  const Mat3<S> RI = mul(X.R, Ic_s);
  Inertia<S> r{S(Y.m), scale(S(Y.m), c), {}};
  const S mcc = dot(c, c) * Y.m;
  // Symmetric: the upper triangle is computed and mirrored.
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      const S rot = RI[3 * i] * X.R[3 * j] + RI[3 * i + 1] * X.R[3 * j + 1] + RI[3 * i + 2] * X.R[3 * j + 2];
      r.I[3 * i + j] = r.I[3 * j + i] = (i == j ? rot + mcc : rot) - r.h[i] * c[j];
    }
  return r;
}

// The quantities of (q, v), base frame. Per dof: axis; per slot: velocity, the body's own
// inertia Y, the velocity-product acceleration v_d (vel x S_d) of its joint, and the subtree
// sums Yc (inertia), Dc (inertia rate) and H (momentum).
template <class S>
struct BaseFrameMotion {
  std::vector<Motion<S>> axis;
  std::vector<int> slot_of_dof;
  std::vector<Motion<S>> vel, vel_product;
  std::vector<Inertia<S>> Y, Yc, Dc;
  std::vector<Force<S>> H;
  Motion<S> gravity;  // the base's acceleration offset, -g in the base frame
};

template <class S>
BaseFrameMotion<S> base_frame_motion(const RobotModel& model, const Config<S>& c, const S* v) {
  const int nv = model.nv(), n = model.nj() + 1, nb = model.base_dofs();
  Config<S> in_base = c;
  in_base.base = {identity3<S>(), {S(0.0), S(0.0), S(0.0)}};
  const Kinematics<S> k = forward_placements(model, in_base);
  const Vec3<S> g{S(-model.gravity[0]), S(-model.gravity[1]), S(-model.gravity[2])};
  BaseFrameMotion<S> st{std::vector<Motion<S>>(nv), std::vector<int>(nv), std::vector<Motion<S>>(n),
                        std::vector<Motion<S>>(n, zero_motion<S>()), std::vector<Inertia<S>>(n, zero_inertia<S>()),
                        {}, std::vector<Inertia<S>>(n, zero_inertia<S>()), std::vector<Force<S>>(n, zero_force<S>()),
                        {mul_transpose(c.base.R, g), {S(0.0), S(0.0), S(0.0)}}};
  for (int s = 0; s < n; ++s) {
    if (s == 0) {
      st.vel[0] = zero_motion<S>();
      for (int d = 0; d < nb; ++d) {
        st.axis[d] = act(k.oM[0], base_unit_motion<S>(d));
        st.slot_of_dof[d] = 0;
        st.vel[0] = st.vel[0] + scale(v[d], st.axis[d]);
      }
      if (!model.free_flyer) continue;  // a fixed base: no inertia, no momentum
    } else {
      const Body& b = model.bodies[s - 1];
      const int d = b.idx_v;
      st.axis[d] = act(k.oM[s], joint_axis_motion<S>(b));
      st.slot_of_dof[d] = s;
      st.vel[s] = st.vel[slot_of_parent(b)] + scale(v[d], st.axis[d]);
      st.vel_product[s] = scale(v[d], cross_motion(st.vel[s], st.axis[d]));
    }
    st.Y[s] = placed_inertia(k.oM[s], s == 0 ? model.root_inertia : model.bodies[s - 1].inertia);
    st.Dc[s] = inertia_rate(st.Y[s], st.vel[s]);
    st.H[s] = mul(st.Y[s], st.vel[s]);
  }
  st.Yc = st.Y;
  for (int s = n - 1; s >= 1; --s) {
    const int p = slot_of_parent(model.bodies[s - 1]);
    st.Yc[p] = st.Yc[p] + st.Yc[s];
    st.Dc[p] = st.Dc[p] + st.Dc[s];
    st.H[p] = st.H[p] + st.H[s];
  }
  return st;
}

// Subtree forces at joint accelerations a, with the slots' accelerations (gravity included).
template <class S>
std::vector<Force<S>> subtree_forces(const RobotModel& model, const BaseFrameMotion<S>& st, const S* a,
                                     std::vector<Motion<S>>& acc) {
  const int n = model.nj() + 1;
  acc.assign(n, st.gravity);
  std::vector<Force<S>> F(n, zero_force<S>());
  for (int s = 0; s < n; ++s) {
    if (s == 0) {
      for (int d = 0; d < model.base_dofs(); ++d) acc[0] = acc[0] + scale(a[d], st.axis[d]);
      if (!model.free_flyer) continue;
    } else {
      const Body& b = model.bodies[s - 1];
      acc[s] = acc[slot_of_parent(b)] + scale(a[b.idx_v], st.axis[b.idx_v]) + st.vel_product[s];
    }
    F[s] = body_force(st.Y[s], st.vel[s], acc[s]);
  }
  for (int s = n - 1; s >= 1; --s) {
    const int p = slot_of_parent(model.bodies[s - 1]);
    F[p] = F[p] + F[s];
  }
  return F;
}

// Factors of M (as mass_factors), with M(k, d) = S_k . Yc_d S_d for k on d's path to the root.
template <class S>
std::vector<S> mass_factors(const RobotModel& model, const BaseFrameMotion<S>& st) {
  const int nv = model.nv();
  const std::vector<int> lambda = dof_parents(model);
  std::vector<S> H(static_cast<std::size_t>(nv * nv), S(0.0));
  for (int d = 0; d < nv; ++d) {
    const Force<S> f = mul(st.Yc[st.slot_of_dof[d]], st.axis[d]);
    for (int k = d; k >= 0; k = lambda[k]) H[k + nv * d] = H[d + nv * k] = dot(st.axis[k], f);
  }
  ltdl(lambda, H.data());
  return H;
}

// a = M^{-1} (tau - b(q, v)), given the factors.
template <class S>
void forward_dynamics(const RobotModel& model, const BaseFrameMotion<S>& st, const std::vector<S>& factors,
                      const S* tau, S* a) {
  const std::vector<S> zero(model.nv(), S(0.0));
  std::vector<Motion<S>> acc;
  const std::vector<Force<S>> F = subtree_forces(model, st, zero.data(), acc);
  for (int d = 0; d < model.nv(); ++d) a[d] = tau[d] - dot(st.axis[d], F[st.slot_of_dof[d]]);
  ltdl_solve(dof_parents(model), factors.data(), a);
}

}  // namespace codegen
