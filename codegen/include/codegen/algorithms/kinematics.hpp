// Forward kinematics over the tree, and the frame, centre-of-mass and centroidal quantities
// built on it. Slot 0 of every per-body array is the root body; body i lives in slot i + 1.
#pragma once

#include <vector>

#include "codegen/algorithms/config.hpp"

namespace codegen {

inline int slot_of_parent(const Body& b) { return b.parent + 1; }

template <class S>
struct Kinematics {
  std::vector<SE3<S>> X;      // X_parent_body per slot (slot 0: X_WB of the root)
  std::vector<SE3<S>> oM;     // world placement per slot
  std::vector<Motion<S>> v;   // spatial velocity, body frame
  std::vector<Motion<S>> a;   // spatial acceleration, body frame (minus gravity if requested)
};

enum class Order { Position, Velocity, Acceleration };

// v, a: generalized velocity and acceleration (nv), may be null below their order.
// `with_gravity` adds the Featherstone trick a_root -= g, as RNEA wants.
template <class S>
Kinematics<S> forward_kinematics(const RobotModel& model, const Config<S>& c, const S* v, const S* a, Order order,
                                 bool with_gravity = false) {
  const int n = model.nj() + 1;
  Kinematics<S> k{std::vector<SE3<S>>(n), std::vector<SE3<S>>(n), {}, {}};
  k.X[0] = c.base;
  k.oM[0] = c.base;
  const bool vel = order != Order::Position, acc = order == Order::Acceleration;
  if (vel) k.v.assign(n, zero_motion<S>());
  if (acc) k.a.assign(n, zero_motion<S>());
  if (model.free_flyer) {
    if (vel) k.v[0] = {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    if (acc) k.a[0] = {{a[0], a[1], a[2]}, {a[3], a[4], a[5]}};
  }
  if (acc && with_gravity) {
    const Vec3<S> g{S(model.gravity[0]), S(model.gravity[1]), S(model.gravity[2])};
    k.a[0].lin = k.a[0].lin - mul_transpose(c.base.R, g);
  }
  for (int i = 0; i < model.nj(); ++i) {
    const Body& b = model.bodies[i];
    const int s = i + 1, p = slot_of_parent(b);
    k.X[s] = joint_transform(b, c.joints[i]);
    k.oM[s] = compose(k.oM[p], k.X[s]);
    if (!vel) continue;
    const Motion<S> vj = scale(v[b.idx_v], joint_axis_motion<S>(b));
    k.v[s] = act_inv(k.X[s], k.v[p]) + vj;
    if (!acc) continue;
    k.a[s] = act_inv(k.X[s], k.a[p]) + scale(a[b.idx_v], joint_axis_motion<S>(b)) + cross_motion(k.v[s], vj);
  }
  return k;
}

// Placements only.
template <class S>
Kinematics<S> forward_placements(const RobotModel& model, const Config<S>& c) {
  return forward_kinematics(model, c, static_cast<const S*>(nullptr), static_cast<const S*>(nullptr), Order::Position);
}

// Frame f's spatial velocity/acceleration in its own frame; classical acceleration adds w x v.
template <class S> Motion<S> frame_motion(const Frame& f, const std::vector<Motion<S>>& per_slot) {
  return act_inv(lift<S>(f.placement), per_slot[f.body + 1]);
}
template <class S> SE3<S> frame_placement(const Frame& f, const Kinematics<S>& k) {
  return compose(k.oM[f.body + 1], lift<S>(f.placement));
}
template <class S> Motion<S> classical(const Motion<S>& spatial_acc, const Motion<S>& vel) {
  return {spatial_acc.lin + cross(vel.ang, vel.lin), spatial_acc.ang};
}

// Column j of the world ("spatial", at the world origin) Jacobian of every dof, by slot.
// Calls fn(dof_index, slot_of_that_dof, motion_in_world).
template <class S, class Fn>
void for_each_dof_world_motion(const RobotModel& model, const Kinematics<S>& k, Fn&& fn) {
  if (model.free_flyer)
    for (int d = 0; d < 6; ++d) fn(d, 0, act(k.oM[0], base_unit_motion<S>(d)));
  for (int i = 0; i < model.nj(); ++i) fn(model.bodies[i].idx_v, i + 1, act(k.oM[i + 1], joint_axis_motion<S>(model.bodies[i])));
}

// Is slot `ancestor` on the path from the root to slot `s` (inclusive)?
inline bool supports(const RobotModel& model, int ancestor, int s) {
  while (s > ancestor) s = slot_of_parent(model.bodies[s - 1]);
  return s == ancestor;
}

// The dofs whose motion moves `body` (-1: the root): its joint and all before it, the base's
// last, in that order (the contact kernels' summation order depends on it).
inline std::vector<int> path_dofs(const RobotModel& model, int body) {
  std::vector<int> dofs;
  for (int b = body; b >= 0; b = model.bodies[b].parent) dofs.push_back(model.bodies[b].idx_v);
  for (int d = 0; d < model.base_dofs(); ++d) dofs.push_back(d);
  return dofs;
}

enum class ReferenceFrame { Local, World, LocalWorldAligned };

// 6 x nv frame Jacobian, column-major into J (zeroed first).
template <class S>
void frame_jacobian(const RobotModel& model, const Kinematics<S>& k, const Frame& f, ReferenceFrame rf, S* J) {
  const int nv = model.nv();
  for (int e = 0; e < 6 * nv; ++e) J[e] = S(0.0);
  const SE3<S> oMf = frame_placement(f, k);
  for_each_dof_world_motion(model, k, [&](int d, int slot, const Motion<S>& w) {
    if (!supports(model, slot, f.body + 1)) return;
    Motion<S> col = w;
    if (rf == ReferenceFrame::Local) col = act_inv(oMf, w);
    if (rf == ReferenceFrame::LocalWorldAligned) col = {w.lin + cross(w.ang, oMf.p), w.ang};
    for (int r = 0; r < 3; ++r) J[6 * d + r] = col.lin[r], J[6 * d + 3 + r] = col.ang[r];
  });
}

// Subtree mass and first moment (world), per slot; used by the CoM and its Jacobian.
template <class S>
void subtree_mass_moments(const RobotModel& model, const Kinematics<S>& k, std::vector<S>& mass,
                          std::vector<Vec3<S>>& moment) {
  const int n = model.nj() + 1;
  mass.assign(n, S(0.0));
  moment.assign(n, {S(0.0), S(0.0), S(0.0)});
  for (int s = n - 1; s >= 0; --s) {
    const Inertia<double>& Y = s == 0 ? model.root_inertia : model.bodies[s - 1].inertia;
    if (s > 0 || model.free_flyer) {
      mass[s] = mass[s] + S(Y.m);
      const Vec3<S> h{S(Y.h[0]), S(Y.h[1]), S(Y.h[2])};
      moment[s] = moment[s] + mul(k.oM[s].R, h) + scale(S(Y.m), k.oM[s].p);
    }
    if (s > 0) {
      const int p = slot_of_parent(model.bodies[s - 1]);
      mass[p] = mass[p] + mass[s];
      moment[p] = moment[p] + moment[s];
    }
  }
}

// Centre of mass (world) and, if J is not null, its 3 x nv Jacobian (column-major).
template <class S>
Vec3<S> center_of_mass(const RobotModel& model, const Kinematics<S>& k, S* J) {
  std::vector<S> mass;
  std::vector<Vec3<S>> moment;
  subtree_mass_moments(model, k, mass, moment);
  const double total = model.total_mass();
  if (J != nullptr) {
    for_each_dof_world_motion(model, k, [&](int d, int slot, const Motion<S>& w) {
      // Velocity of the subtree's CoM point due to this dof, weighted by its mass share.
      const Vec3<S> col = scale(S(1.0 / total), scale(mass[slot], w.lin) + cross(w.ang, moment[slot]));
      for (int r = 0; r < 3; ++r) J[3 * d + r] = col[r];
    });
  }
  return scale(S(1.0 / total), moment[0]);
}

}  // namespace codegen
