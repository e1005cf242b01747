#include "runtime/state_multibody.hpp"

#include <stdexcept>

namespace runtime {

namespace {
// The kernel writes a contiguous nv x nv column-major block; it is moved to the top-left corner
// of J (ndx x ndx) and the rest of J is filled as [[block, 0], [0, s I]]. When J is contiguous
// the kernel writes into J's own first nv*nv entries and the block is moved in place: columns go
// from the last one backwards, each destination index is >= its source index, and the sources
// not yet moved lie below every destination written.
// A J that is a block of a larger matrix (outer stride > rows) would have entries outside J
// clobbered by the contiguous write; those go through a stack buffer instead.
constexpr int kMaxNv = 64;

template <class Kernel>
void callAndPlace(MatRef A, MatRef B, int nv, double sa, double sb, Kernel&& kernel) {
  const bool a_dense = A.outerStride() == A.rows(), b_dense = B.outerStride() == B.rows();
  double bufA[kMaxNv * kMaxNv];  // used only for a strided J (no initialisation cost)
  double bufB[kMaxNv * kMaxNv];
  kernel(a_dense ? A.data() : bufA, b_dense ? B.data() : bufB);
  auto place = [nv](MatRef J, const double* src, double s) {
    double* p = J.data();
    const Eigen::Index ld = J.outerStride();
    for (int j = nv - 1; j >= 0; --j)
      for (int i = nv - 1; i >= 0; --i) p[i + j * ld] = src[i + j * nv];
    const Eigen::Index n = J.rows();
    J.block(nv, 0, n - nv, nv).setZero();
    J.block(0, nv, n, n - nv).setZero();
    J.block(nv, nv, n - nv, n - nv).diagonal().setConstant(s);
  };
  place(A, a_dense ? A.data() : bufA, sa);
  place(B, b_dense ? B.data() : bufB, sb);
}

}  // namespace

StateMultibody::StateMultibody(int nq, int nv, const ConfigurationKernels& k)
    : StateSpace(nq + nv, 2 * nv), nq_(nq), nv_(nv), k_(k) {
  if (nq <= 0 || nv <= 0 || nv > kMaxNv || !k.integrate || !k.difference || !k.integrate_jacobians || !k.difference_jacobians)
    throw std::invalid_argument("StateMultibody: bad dimensions or missing kernel");
}

void StateMultibody::integrate(ConstVecRef x, ConstVecRef dx, VecRef out) const {
  k_.integrate(x.data(), dx.data(), out.data());
  out.tail(nv_) = x.tail(nv_) + dx.tail(nv_);
}

void StateMultibody::difference(ConstVecRef x0, ConstVecRef x1, VecRef out) const {
  k_.difference(x0.data(), x1.data(), out.data());
  out.tail(nv_) = x1.tail(nv_) - x0.tail(nv_);
}

void StateMultibody::integrateJacobians(ConstVecRef x, ConstVecRef dx, MatRef J_x, MatRef J_dx) const {
  callAndPlace(J_x, J_dx, nv_, 1.0, 1.0,
               [&](double* a, double* b) { k_.integrate_jacobians(x.data(), dx.data(), a, b); });
}

void StateMultibody::differenceJacobians(ConstVecRef x0, ConstVecRef x1, MatRef J_x0, MatRef J_x1) const {
  callAndPlace(J_x0, J_x1, nv_, -1.0, 1.0,
               [&](double* a, double* b) { k_.difference_jacobians(x0.data(), x1.data(), a, b); });
}

}  // namespace runtime
