// Inverse dynamics (RNEA), the mass matrix (CRBA), its tree-sparse L^T D L factorisation
// (Featherstone, RBDA section 6.5), forward dynamics and the centroidal momentum matrix.
#pragma once

#include <vector>

#include "codegen/algorithms/kinematics.hpp"

namespace codegen {

// Spatial force of a body's inertia for its motion: I a + v x* I v.
template <class S>
Force<S> body_force(const Inertia<S>& Y, const Motion<S>& v, const Motion<S>& a) {
  return mul(Y, a) + cross_force(v, mul(Y, v));
}

template <class S> Inertia<S> slot_inertia(const RobotModel& model, int s) {
  return lift<S>(s == 0 ? model.root_inertia : model.bodies[s - 1].inertia);
}

// tau = M(q) a + C(q, v) v + g(q) - sum_i J_i^T f_ext_i, with f_ext per slot in body frames (may be null).
template <class S>
void rnea(const RobotModel& model, const Config<S>& c, const S* v, const S* a, S* tau, bool with_gravity = true,
          const std::vector<Force<S>>* f_ext = nullptr) {
  const Kinematics<S> k = forward_kinematics(model, c, v, a, Order::Acceleration, with_gravity);
  const int n = model.nj() + 1;
  std::vector<Force<S>> f(n, zero_force<S>());
  for (int s = model.free_flyer ? 0 : 1; s < n; ++s) f[s] = body_force(slot_inertia<S>(model, s), k.v[s], k.a[s]);
  if (f_ext != nullptr)
    for (int s = 0; s < n; ++s) f[s] = f[s] - (*f_ext)[s];
  for (int s = n - 1; s >= 1; --s) {
    const Body& b = model.bodies[s - 1];
    tau[b.idx_v] = dot(joint_axis_motion<S>(b), f[s]);
    const int p = slot_of_parent(b);
    f[p] = f[p] + act(k.X[s], f[s]);
  }
  if (model.free_flyer)
    for (int r = 0; r < 3; ++r) tau[r] = f[0].f[r], tau[3 + r] = f[0].n[r];
}

// Composite inertias per slot, each in its body's frame.
template <class S>
std::vector<Inertia<S>> composite_inertias(const RobotModel& model, const Kinematics<S>& k) {
  const int n = model.nj() + 1;
  std::vector<Inertia<S>> Ic(n);
  for (int s = 0; s < n; ++s) Ic[s] = slot_inertia<S>(model, s);
  for (int s = n - 1; s >= 1; --s) {
    const int p = slot_of_parent(model.bodies[s - 1]);
    Ic[p] = Ic[p] + act(k.X[s], Ic[s]);
  }
  return Ic;
}

// Calls fn(dof, force) for every dof of slot s, with force = Ic_s S_dof expressed in slot s.
template <class S, class Fn>
void for_each_dof_composite_force(const RobotModel& model, const std::vector<Inertia<S>>& Ic, int s, Fn&& fn) {
  if (s == 0) {
    if (model.free_flyer)
      for (int d = 0; d < 6; ++d) fn(d, mul(Ic[0], base_unit_motion<S>(d)));
    return;
  }
  const Body& b = model.bodies[s - 1];
  fn(b.idx_v, mul(Ic[s], joint_axis_motion<S>(b)));
}

// Joint-space mass matrix, nv x nv column-major, both triangles filled (zeros off the tree).
template <class S>
void crba(const RobotModel& model, const Config<S>& c, S* M) {
  const int nv = model.nv(), n = model.nj() + 1;
  for (int e = 0; e < nv * nv; ++e) M[e] = S(0.0);
  const Kinematics<S> k = forward_placements(model, c);
  const std::vector<Inertia<S>> Ic = composite_inertias(model, k);
  auto set = [&](int r, int col, const S& x) { M[r + nv * col] = x, M[col + nv * r] = x; };
  for (int s = n - 1; s >= 0; --s) {
    for_each_dof_composite_force(model, Ic, s, [&](int d, Force<S> F) {
      // Walk F up to the root, projecting it on every ancestor dof (and this slot's own dofs).
      for (int j = s;; j = slot_of_parent(model.bodies[j - 1])) {
        if (j == 0) {
          if (model.free_flyer)
            for (int r = 0; r < 3; ++r) set(r, d, F.f[r]), set(3 + r, d, F.n[r]);
          break;
        }
        const Body& bj = model.bodies[j - 1];
        if (j != s || bj.idx_v <= d) set(bj.idx_v, d, dot(joint_axis_motion<S>(bj), F));
        F = act(k.X[j], F);
      }
    });
  }
}

// Parent of each dof in the tree's dof ordering (-1: none), for the sparse factorisation.
inline std::vector<int> dof_parents(const RobotModel& model) {
  std::vector<int> lambda(model.nv(), -1);
  for (int d = 1; d < model.base_dofs(); ++d) lambda[d] = d - 1;
  for (const Body& b : model.bodies)
    lambda[b.idx_v] = b.parent >= 0 ? model.bodies[b.parent].idx_v : model.base_dofs() - 1;
  return lambda;
}

// In place M = L^T D L: D on the diagonal, L (unit lower, tree-sparse) below it, column-major.
template <class S>
void ltdl(const std::vector<int>& lambda, S* H) {
  const int n = static_cast<int>(lambda.size());
  auto h = [&](int r, int c) -> S& { return H[r + n * c]; };
  for (int k = n - 1; k >= 0; --k) {
    for (int i = lambda[k]; i >= 0; i = lambda[i]) {
      const S ratio = h(k, i) / h(k, k);
      for (int j = i; j >= 0; j = lambda[j]) h(i, j) = h(i, j) - ratio * h(k, j);
      h(k, i) = ratio;
    }
  }
}

// x <- L^{-T} x: from the leaves to the root, so a sparse x only fills its ancestors.
template <class S>
void ltdl_solve_transposed(const std::vector<int>& lambda, const S* H, S* x) {
  const int n = static_cast<int>(lambda.size());
  for (int i = n - 1; i >= 0; --i)
    for (int j = lambda[i]; j >= 0; j = lambda[j]) x[j] = x[j] - H[i + n * j] * x[i];
}

// x <- L^{-1} D^{-1} x.
template <class S>
void ltdl_solve_diagonal_and_lower(const std::vector<int>& lambda, const S* H, S* x) {
  const int n = static_cast<int>(lambda.size());
  for (int i = 0; i < n; ++i) x[i] = x[i] / H[i + n * i];
  for (int i = 0; i < n; ++i)
    for (int j = lambda[i]; j >= 0; j = lambda[j]) x[i] = x[i] - H[i + n * j] * x[j];
}

// x <- M^{-1} x with the factors of ltdl.
template <class S>
void ltdl_solve(const std::vector<int>& lambda, const S* H, S* x) {
  ltdl_solve_transposed(lambda, H, x);
  ltdl_solve_diagonal_and_lower(lambda, H, x);
}

// Mass matrix factors (nv x nv) for q.
template <class S>
std::vector<S> mass_factors(const RobotModel& model, const Config<S>& c) {
  std::vector<S> H(static_cast<std::size_t>(model.nv() * model.nv()));
  crba(model, c, H.data());
  ltdl(dof_parents(model), H.data());
  return H;
}

// a = M^{-1} (tau - b(q, v)), given the factors.
template <class S>
void forward_dynamics(const RobotModel& model, const Config<S>& c, const std::vector<S>& factors, const S* v,
                      const S* tau, S* a) {
  const int nv = model.nv();
  std::vector<S> zero(nv, S(0.0));
  rnea(model, c, v, zero.data(), a);
  for (int i = 0; i < nv; ++i) a[i] = tau[i] - a[i];
  ltdl_solve(dof_parents(model), factors.data(), a);
}

// M^{-1}, nv x nv column-major, from the factors (unit right-hand sides keep the sparsity).
template <class S>
void mass_inverse(const RobotModel& model, const std::vector<S>& factors, S* Minv) {
  const int nv = model.nv();
  const std::vector<int> lambda = dof_parents(model);
  for (int col = 0; col < nv; ++col) {
    S* x = Minv + nv * col;
    for (int r = 0; r < nv; ++r) x[r] = S(r == col ? 1.0 : 0.0);
    ltdl_solve(lambda, factors.data(), x);
  }
}

// Centroidal momentum matrix A_g (6 x nv, column-major): [linear; angular about the CoM], world axes.
template <class S>
void centroidal_momentum_matrix(const RobotModel& model, const Config<S>& c, S* Ag) {
  const Kinematics<S> k = forward_placements(model, c);
  const std::vector<Inertia<S>> Ic = composite_inertias(model, k);
  const Vec3<S> com = center_of_mass(model, k, static_cast<S*>(nullptr));
  for (int e = 0; e < 6 * model.nv(); ++e) Ag[e] = S(0.0);
  for (int s = 0; s < model.nj() + 1; ++s)
    for_each_dof_composite_force(model, Ic, s, [&](int d, const Force<S>& F) {
      const Force<S> w = act(k.oM[s], F);          // momentum at the world origin
      const Vec3<S> n_com = w.n - cross(com, w.f);  // moved to the CoM
      for (int r = 0; r < 3; ++r) Ag[6 * d + r] = w.f[r], Ag[6 * d + 3 + r] = n_com[r];
    });
}

}  // namespace codegen
