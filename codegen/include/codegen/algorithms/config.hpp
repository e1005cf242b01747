// Configuration in the form the algorithms use: the root body's world placement and the
// joint coordinates. Built from q = [p, quaternion (x, y, z, w), joints] for a free-flyer.
#pragma once

#include <vector>

#include "codegen/robot_model.hpp"

namespace codegen {

template <class S>
struct Config {
  SE3<S> base;            // X_WB of the root body (identity for a fixed base)
  std::vector<S> joints;  // one coordinate per body
};

template <class S>
Config<S> make_config(const RobotModel& model, const S* q) {
  Config<S> c{{identity3<S>(), {S(0.0), S(0.0), S(0.0)}}, {}};
  int offset = 0;
  if (model.free_flyer) {
    const S &x = q[3], &y = q[4], &z = q[5], &w = q[6];  // assumed unit
    c.base.R = {S(1.0) - (y * y + z * z) * 2.0, (x * y - z * w) * 2.0, (x * z + y * w) * 2.0,
                (x * y + z * w) * 2.0, S(1.0) - (x * x + z * z) * 2.0, (y * z - x * w) * 2.0,
                (x * z - y * w) * 2.0, (y * z + x * w) * 2.0, S(1.0) - (x * x + y * y) * 2.0};
    c.base.p = {q[0], q[1], q[2]};
    offset = 7;
  }
  c.joints.assign(q + offset, q + offset + model.nj());
  return c;
}

// Rotation about a unit axis; coordinate axes get the exact sparse form so zeros fold.
template <class S>
Mat3<S> axis_rotation(const Vec3<double>& a, const S& angle) {
  using std::cos;
  using std::sin;
  const S c = cos(angle), s = sin(angle);
  const S O(0.0), I(1.0);
  if (a[0] == 1 && a[1] == 0 && a[2] == 0) return {I, O, O, O, c, -s, O, s, c};
  if (a[0] == 0 && a[1] == 1 && a[2] == 0) return {c, O, s, O, I, O, -s, O, c};
  if (a[0] == 0 && a[1] == 0 && a[2] == 1) return {c, -s, O, s, c, O, O, O, I};
  const S t = I - c;
  const double x = a[0], y = a[1], z = a[2];
  return {t * (x * x) + c,     t * (x * y) - s * z, t * (x * z) + s * y, t * (x * y) + s * z, t * (y * y) + c,
          t * (y * z) - s * x, t * (x * z) - s * y, t * (y * z) + s * x, t * (z * z) + c};
}

template <class S>
SE3<S> lift(const SE3<double>& X) {
  SE3<S> r;
  for (int k = 0; k < 9; ++k) r.R[k] = S(X.R[k]);
  for (int k = 0; k < 3; ++k) r.p[k] = S(X.p[k]);
  return r;
}

// X_parent_body(q_i): the fixed joint placement composed with the joint's own motion.
template <class S>
SE3<S> joint_transform(const Body& body, const S& qi) {
  const SE3<S> X0 = lift<S>(body.placement);
  if (body.type == JointType::Revolute) return {mul(X0.R, axis_rotation(body.axis, qi)), X0.p};
  const Vec3<S> axis{S(body.axis[0]), S(body.axis[1]), S(body.axis[2])};
  return {X0.R, X0.p + mul(X0.R, scale(qi, axis))};
}

// The joint's motion subspace column S_i (unit joint velocity) in the body frame.
template <class S>
Motion<S> joint_axis_motion(const Body& body) {
  const Vec3<S> axis{S(body.axis[0]), S(body.axis[1]), S(body.axis[2])};
  const Vec3<S> zero{S(0.0), S(0.0), S(0.0)};
  return body.type == JointType::Revolute ? Motion<S>{zero, axis} : Motion<S>{axis, zero};
}

template <class S>
Inertia<S> lift(const Inertia<double>& Y) {
  Inertia<S> r{S(Y.m), {S(Y.h[0]), S(Y.h[1]), S(Y.h[2])}, {}};
  for (int k = 0; k < 9; ++k) r.I[k] = S(Y.I[k]);
  return r;
}

// Unit vector e_k of the base's 6-D velocity, as a Motion (linear first, as in v).
template <class S>
Motion<S> base_unit_motion(int k) {
  Motion<S> m = zero_motion<S>();
  (k < 3 ? m.lin : m.ang)[k % 3] = S(1.0);
  return m;
}

}  // namespace codegen
