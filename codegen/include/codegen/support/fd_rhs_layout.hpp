// Column layout of the right-hand sides that forward_dynamics_derivatives solves with the
// mass-matrix factors: a row-major X with nv rows,
//   [dtau/dq without the free-flyer's translation columns | dtau/dv | identity | zero padding],
// written in place by the straight-line kernel forward_dynamics_derivatives_rhs, so that no
// copy or transposition precedes the row solves. dtau/dq's base translation columns are
// identically zero (moving the whole robot in a uniform gravity field changes no torque), so
// they are neither stored nor solved, and da/dq's first three columns are zero.
#pragma once

namespace codegen::support {

struct FdRhsLayout {
  int skip;    // leading columns of dtau/dq not stored (3 for a free-flyer, else 0)
  int dq;      // first column of dtau/dq (its column skip)
  int dv;      // first column of dtau/dv
  int tau;     // first column of the identity (da/dtau)
  int cols;    // columns in use
  int stride;  // row length: cols rounded up to the row kernels' block of sixteen
};

constexpr FdRhsLayout fd_rhs_layout(int nv, bool free_flyer) {
  const int skip = free_flyer ? 3 : 0, cols = 3 * nv - skip;
  return {skip, 0, nv - skip, 2 * nv - skip, cols, (cols + 15) / 16 * 16};
}

}  // namespace codegen::support
