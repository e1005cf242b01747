// Spatial algebra over any scalar (double, Dual, Sym), in the body-local convention of
// Featherstone and Pinocchio: a Motion is (linear, angular) at a frame's origin in its
// axes, a Force is (force, moment) likewise. Plain aggregates, no expression templates,
// so that Sym instantiations stay cheap to compile.
#pragma once

#include <array>
#include <cmath>

namespace codegen {

template <class S> using Vec3 = std::array<S, 3>;
template <class S> using Mat3 = std::array<S, 9>;  // row-major

template <class S> Vec3<S> operator+(const Vec3<S>& a, const Vec3<S>& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
template <class S> Vec3<S> operator-(const Vec3<S>& a, const Vec3<S>& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
template <class S> Vec3<S> operator-(const Vec3<S>& a) { return {-a[0], -a[1], -a[2]}; }
template <class S> Vec3<S> scale(const S& s, const Vec3<S>& a) { return {s * a[0], s * a[1], s * a[2]}; }
template <class S> S dot(const Vec3<S>& a, const Vec3<S>& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
template <class S> Vec3<S> cross(const Vec3<S>& a, const Vec3<S>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

template <class S> Vec3<S> mul(const Mat3<S>& R, const Vec3<S>& x) {
  return {R[0] * x[0] + R[1] * x[1] + R[2] * x[2], R[3] * x[0] + R[4] * x[1] + R[5] * x[2],
          R[6] * x[0] + R[7] * x[1] + R[8] * x[2]};
}
template <class S> Vec3<S> mul_transpose(const Mat3<S>& R, const Vec3<S>& x) {
  return {R[0] * x[0] + R[3] * x[1] + R[6] * x[2], R[1] * x[0] + R[4] * x[1] + R[7] * x[2],
          R[2] * x[0] + R[5] * x[1] + R[8] * x[2]};
}
template <class S> Mat3<S> mul(const Mat3<S>& A, const Mat3<S>& B) {
  Mat3<S> C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
  return C;
}
template <class S> Mat3<S> transpose(const Mat3<S>& A) { return {A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8]}; }
template <class S> Mat3<S> identity3() { return {S(1.0), S(0.0), S(0.0), S(0.0), S(1.0), S(0.0), S(0.0), S(0.0), S(1.0)}; }
template <class S> Mat3<S> skew(const Vec3<S>& w) { return {S(0.0), -w[2], w[1], w[2], S(0.0), -w[0], -w[1], w[0], S(0.0)}; }

template <class S>
struct Motion {
  Vec3<S> lin, ang;
};
template <class S>
struct Force {
  Vec3<S> f, n;
};
template <class S> Motion<S> operator+(const Motion<S>& a, const Motion<S>& b) { return {a.lin + b.lin, a.ang + b.ang}; }
template <class S> Force<S> operator+(const Force<S>& a, const Force<S>& b) { return {a.f + b.f, a.n + b.n}; }
template <class S> Force<S> operator-(const Force<S>& a, const Force<S>& b) { return {a.f - b.f, a.n - b.n}; }
template <class S> Motion<S> zero_motion() { return {{S(0.0), S(0.0), S(0.0)}, {S(0.0), S(0.0), S(0.0)}}; }
template <class S> Force<S> zero_force() { return {{S(0.0), S(0.0), S(0.0)}, {S(0.0), S(0.0), S(0.0)}}; }
template <class S> Motion<S> scale(const S& s, const Motion<S>& m) { return {scale(s, m.lin), scale(s, m.ang)}; }

// Motion cross product a x b (velocity-dependent acceleration terms).
template <class S> Motion<S> cross_motion(const Motion<S>& a, const Motion<S>& b) {
  return {cross(a.ang, b.lin) + cross(a.lin, b.ang), cross(a.ang, b.ang)};
}
// Force cross product a x* f.
template <class S> Force<S> cross_force(const Motion<S>& a, const Force<S>& f) {
  return {cross(a.ang, f.f), cross(a.ang, f.n) + cross(a.lin, f.f)};
}
template <class S> S dot(const Motion<S>& m, const Force<S>& f) { return dot(m.lin, f.f) + dot(m.ang, f.n); }

// Placement X_PC of frame C in frame P: x_P = R x_C + p.
template <class S>
struct SE3 {
  Mat3<S> R;
  Vec3<S> p;
};
template <class S> SE3<S> compose(const SE3<S>& a, const SE3<S>& b) { return {mul(a.R, b.R), mul(a.R, b.p) + a.p}; }
template <class S> SE3<S> inverse(const SE3<S>& X) {
  Mat3<S> Rt = transpose(X.R);
  return {Rt, -mul(Rt, X.p)};
}
// Motion m given in P, re-expressed at C's origin in C's axes.
template <class S> Motion<S> act_inv(const SE3<S>& X, const Motion<S>& m) {
  return {mul_transpose(X.R, m.lin + cross(m.ang, X.p)), mul_transpose(X.R, m.ang)};
}
// Motion m given in C, expressed in P.
template <class S> Motion<S> act(const SE3<S>& X, const Motion<S>& m) {
  Vec3<S> ang = mul(X.R, m.ang);
  return {mul(X.R, m.lin) + cross(X.p, ang), ang};
}
// Force f given in C, expressed in P.
template <class S> Force<S> act(const SE3<S>& X, const Force<S>& f) {
  Vec3<S> force = mul(X.R, f.f);
  return {force, mul(X.R, f.n) + cross(X.p, force)};
}
// Force f given in P, re-expressed at C's origin in C's axes.
template <class S> Force<S> act_inv(const SE3<S>& X, const Force<S>& f) {
  return {mul_transpose(X.R, f.f), mul_transpose(X.R, f.n - cross(X.p, f.f))};
}

// Rigid-body inertia about a frame's origin: mass, first moment h = m c, rotational inertia I_o.
template <class S>
struct Inertia {
  S m;
  Vec3<S> h;
  Mat3<S> I;  // symmetric, about the origin
};
template <class S> Inertia<S> operator+(const Inertia<S>& a, const Inertia<S>& b) {
  Inertia<S> r{a.m + b.m, a.h + b.h, {}};
  for (int k = 0; k < 9; ++k) r.I[k] = a.I[k] + b.I[k];
  return r;
}
template <class S> Force<S> mul(const Inertia<S>& Y, const Motion<S>& v) {
  return {scale(Y.m, v.lin) + cross(v.ang, Y.h), mul(Y.I, v.ang) + cross(Y.h, v.lin)};
}
// Inertia given in C's frame, expressed about P's origin in P's axes.
template <class S> Inertia<S> act(const SE3<S>& X, const Inertia<S>& Y) {
  Vec3<S> Rh = mul(X.R, Y.h);
  const Mat3<S> RI = mul(X.R, Y.I);
  const Vec3<S>& p = X.p;
  // I_P = R I R^T - ([Rh][p] + [p][Rh]) - m [p]^2; expanded as -([a][b] + [b][a]) = 2(a.b)I - a b^T - b a^T.
  // Symmetric: the upper triangle is computed and mirrored.
  Inertia<S> r{Y.m, Rh + scale(Y.m, p), {}};
  S ab = dot(Rh, p), pp = dot(p, p);
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      const S rot = RI[3 * i] * X.R[3 * j] + RI[3 * i + 1] * X.R[3 * j + 1] + RI[3 * i + 2] * X.R[3 * j + 2];
      const S shift = (i == j ? ab * 2.0 + Y.m * pp : S(0.0)) - Rh[i] * p[j] - p[i] * Rh[j] - Y.m * p[i] * p[j];
      r.I[3 * i + j] = r.I[3 * j + i] = rot + shift;
    }
  return r;
}

}  // namespace codegen
