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
// Every formula is covariant; it is evaluated in the base frame (base_frame.hpp).
#pragma once

#include <vector>

#include "codegen/algorithms/base_frame.hpp"

namespace codegen {

template <class S> Motion<S> operator-(const Motion<S>& a, const Motion<S>& b) { return {a.lin - b.lin, a.ang - b.ang}; }
template <class S> S dot(const Force<S>& f, const Motion<S>& m) { return dot(m, f); }

// dtau_dq, dtau_dv: nv x nv column-major; tau (optional): the inverse dynamics itself.
template <class S>
void rnea_derivatives(const RobotModel& model, const BaseFrameMotion<S>& st, const S* a, S* dtau_dq, S* dtau_dv,
                      S* tau = nullptr) {
  const int nv = model.nv(), nb = model.base_dofs();
  const auto &axis = st.axis, &vel = st.vel;
  const auto &Yc = st.Yc, &Dc = st.Dc;
  const auto& H = st.H;
  const auto& slot_of_dof = st.slot_of_dof;
  const Motion<S>& gravity = st.gravity;
  std::vector<Motion<S>> acc;
  const std::vector<Force<S>> F = subtree_forces(model, st, a, acc);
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

template <class S>
void rnea_derivatives(const RobotModel& model, const Config<S>& c, const S* v, const S* a, S* dtau_dq, S* dtau_dv,
                      S* tau = nullptr) {
  rnea_derivatives(model, base_frame_motion(model, c, v), a, dtau_dq, dtau_dv, tau);
}

}  // namespace codegen
