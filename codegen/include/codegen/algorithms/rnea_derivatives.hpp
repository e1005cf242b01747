// Analytic partial derivatives of inverse dynamics, O(n d), in world-frame spatial algebra
// (the structure of Carpentier and Mansard, RSS 2018, derived for this code base):
//
// Moving dof j by its tangent direction moves its subtree rigidly by exp(eps S_j) (S_j in the
// world). With u = S_j x v_p and w = S_j x a_p (p: the body before j; the world, with
// a_p = -g, for base directions), the subtree's total force F_j changes by
//   dF/dq_j = S_j x* F_j - Yc_j (w - u x v_p) - u x* H_j - Dc_j u,
// where Yc, H = sum Y v and Dc = sum dY/dt are subtree sums (Dc has the form of an inertia,
// with zero mass). A dof k before j sees tau_k change by S_k . dF; a dof k after j by
//   dtau_k/dq_j = -alpha_k . (w - u x v_p) + beta_k . u,  alpha_k = Yc_k S_k,
//   beta_k = S_k x* H_k - Dc_k S_k.
// For velocities, dF/dv_j = Dc_j S_j - 2 Yc_j u + S_j x* H_j and, for k after j,
// dtau_k/dv_j = -beta_k . S_j - 2 alpha_k . u. The free-flyer's six dofs share one body, so
// its velocity directions use S x v_0 once instead of 2 u, and base-base pairs take the
// "after" form (the base's own axes move with it).
//
// Every formula is covariant, so the frame they are evaluated in is free: the base frame at this
// instant is used. There the base's six axes are unit vectors (their dot products and cross
// products reduce to picking components), the bodies' placements start from the identity and
// the base position drops out; only gravity needs rotating into it.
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

template <class S> Motion<S> operator-(const Motion<S>& a, const Motion<S>& b) { return {a.lin - b.lin, a.ang - b.ang}; }
template <class S> S dot(const Force<S>& f, const Motion<S>& m) { return dot(m, f); }

// dtau_dq, dtau_dv: nv x nv column-major; tau (optional): the inverse dynamics itself.
template <class S>
void rnea_derivatives(const RobotModel& model, const Config<S>& c, const S* v, const S* a, S* dtau_dq, S* dtau_dv,
                      S* tau = nullptr) {
  const int nv = model.nv(), n = model.nj() + 1, nb = model.base_dofs();
  const bool ff = model.free_flyer;
  // Forward pass, base frame: placements, dof axes, velocities, accelerations, inertias, forces.
  Config<S> in_base = c;
  in_base.base = {identity3<S>(), {S(0.0), S(0.0), S(0.0)}};
  const Kinematics<S> k = forward_placements(model, in_base);
  std::vector<Motion<S>> axis(nv), vel(n), acc(n);
  std::vector<int> slot_of_dof(nv);
  std::vector<Inertia<S>> Yc(n), Dc(n);
  std::vector<Force<S>> H(n), F(n);
  const Vec3<S> g{S(-model.gravity[0]), S(-model.gravity[1]), S(-model.gravity[2])};
  const Motion<S> gravity{mul_transpose(c.base.R, g), {S(0.0), S(0.0), S(0.0)}};
  for (int s = 0; s < n; ++s) {
    if (s == 0) {
      vel[0] = zero_motion<S>();
      acc[0] = gravity;
      for (int d = 0; d < nb; ++d) {
        axis[d] = act(k.oM[0], base_unit_motion<S>(d));
        slot_of_dof[d] = 0;
        vel[0] = vel[0] + scale(v[d], axis[d]);
        acc[0] = acc[0] + scale(a[d], axis[d]);
      }
    } else {
      const Body& b = model.bodies[s - 1];
      const int p = slot_of_parent(b), d = b.idx_v;
      axis[d] = act(k.oM[s], joint_axis_motion<S>(b));
      slot_of_dof[d] = s;
      vel[s] = vel[p] + scale(v[d], axis[d]);
      acc[s] = acc[p] + scale(a[d], axis[d]) + scale(v[d], cross_motion(vel[s], axis[d]));
    }
    if (s == 0 && !ff) {
      Yc[0] = {S(0.0), {S(0.0), S(0.0), S(0.0)}, {}};
      for (auto& e : Yc[0].I) e = S(0.0);
      Dc[0] = Yc[0];
      H[0] = F[0] = zero_force<S>();
      continue;
    }
    const Inertia<S> Y = act(k.oM[s], slot_inertia<S>(model, s));
    Yc[s] = Y;
    Dc[s] = inertia_rate(Y, vel[s]);
    H[s] = mul(Y, vel[s]);
    F[s] = body_force(Y, vel[s], acc[s]);
  }
  // Backward pass: subtree sums.
  for (int s = n - 1; s >= 1; --s) {
    const int p = slot_of_parent(model.bodies[s - 1]);
    Yc[p] = Yc[p] + Yc[s];
    Dc[p] = Dc[p] + Dc[s];
    H[p] = H[p] + H[s];
    F[p] = F[p] + F[s];
  }
  if (tau != nullptr)
    for (int d = 0; d < nv; ++d) tau[d] = dot(axis[d], F[slot_of_dof[d]]);

  // Per dof: the subtree force sensitivities and the projections alpha, beta.
  std::vector<Force<S>> alpha(nv), beta(nv), dFq(nv), dFv(nv);
  std::vector<Motion<S>> u(nv), uv(nv), pq(nv);
  for (int d = 0; d < nv; ++d) {
    const int s = slot_of_dof[d];
    const bool base = d < nb;
    const Motion<S>& vp = base ? zero_motion<S>() : vel[slot_of_parent(model.bodies[s - 1])];
    const Motion<S>& ap = base ? gravity : acc[slot_of_parent(model.bodies[s - 1])];
    const Motion<S>& Sd = axis[d];
    alpha[d] = mul(Yc[s], Sd);
    beta[d] = cross_force(Sd, H[s]) - mul(Dc[s], Sd);
    u[d] = cross_motion(Sd, vp);
    pq[d] = cross_motion(Sd, ap) - cross_motion(u[d], vp);
    dFq[d] = cross_force(Sd, F[s]) - mul(Yc[s], pq[d]) - cross_force(u[d], H[s]) - mul(Dc[s], u[d]);
    // Velocity: a 1-dof joint's own term doubles u; the base's six dofs share v_0.
    uv[d] = base ? cross_motion(Sd, vel[0]) : scale(S(2.0), u[d]);
    dFv[d] = mul(Dc[s], Sd) - mul(Yc[s], uv[d]) + cross_force(Sd, H[s]);
  }
  for (int e = 0; e < nv * nv; ++e) dtau_dq[e] = S(0.0), dtau_dv[e] = S(0.0);
  const std::vector<int> lambda = dof_parents(model);
  for (int d = 0; d < nv; ++d) {
    const bool base = d < nb;
    // Dofs before d (and d itself for a joint): S_k . dF.
    for (int kd = base ? -1 : d; kd >= 0; kd = lambda[kd]) {  // none for a base direction
      dtau_dq[kd + nv * d] = dot(axis[kd], dFq[d]);
      dtau_dv[kd + nv * d] = dot(axis[kd], dFv[d]);
    }
    // Dofs after d (all base dofs too, for a base direction).
    for (int kd = base ? 0 : d + 1; kd < nv; ++kd) {
      if (!base && kd == d) continue;
      if (!base) {
        int x = kd;
        while (x > d) x = lambda[x];
        if (x != d) continue;  // not in d's subtree
      }
      dtau_dq[kd + nv * d] = -dot(alpha[kd], pq[d]) + dot(beta[kd], u[d]);  // u = 0 for a base direction
      dtau_dv[kd + nv * d] = -dot(beta[kd], axis[d]) - dot(alpha[kd], uv[d]);
    }
  }
}

}  // namespace codegen
