// Forward-mode dual number over any scalar: the algorithms run on Dual<double> in the
// reference and on Dual<Sym> in the generator, which turns each directional derivative
// into closed-form straight-line code (zero seeds fold away, so a joint's column only
// touches the bodies it moves).
#pragma once

#include <cmath>

namespace codegen {

template <class S>
struct Dual {
  S v;  // value
  S d;  // derivative along the seeded direction
  Dual() : v(0.0), d(0.0) {}
  Dual(double value) : v(value), d(0.0) {}  // NOLINT: constants mix freely
  Dual(S value, S derivative) : v(value), d(derivative) {}

  Dual& operator+=(const Dual& o) { return *this = *this + o; }
  Dual& operator-=(const Dual& o) { return *this = *this - o; }
  Dual& operator*=(const Dual& o) { return *this = *this * o; }
  Dual& operator/=(const Dual& o) { return *this = *this / o; }

  friend Dual operator+(const Dual& a, const Dual& b) { return {a.v + b.v, a.d + b.d}; }
  friend Dual operator-(const Dual& a, const Dual& b) { return {a.v - b.v, a.d - b.d}; }
  friend Dual operator-(const Dual& a) { return {-a.v, -a.d}; }
  friend Dual operator*(const Dual& a, const Dual& b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
  friend Dual operator/(const Dual& a, const Dual& b) {
    S q = a.v / b.v;
    return {q, (a.d - q * b.d) / b.v};
  }
  friend Dual sin(const Dual& a) {
    using std::cos;
    using std::sin;
    return {sin(a.v), cos(a.v) * a.d};
  }
  friend Dual cos(const Dual& a) {
    using std::cos;
    using std::sin;
    return {cos(a.v), -(sin(a.v) * a.d)};
  }
  friend Dual sqrt(const Dual& a) {
    using std::sqrt;
    S r = sqrt(a.v);
    return {r, a.d / (r * 2.0)};
  }
};

}  // namespace codegen
