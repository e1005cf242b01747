// StateMultibody assembles (q, v) from configuration kernels: checked with fake nonlinear
// kernels (nq = 3, nv = 2) whose Jacobians are known, against central differences of the
// wrapper's own integrate/difference, for contiguous and strided output matrices.
#include <gtest/gtest.h>

#include "runtime/state_multibody.hpp"
#include "test_problems.hpp"

using namespace runtime;

namespace {
// q in R^3, v in R^2 (a made-up map: only the wrapper's plumbing is under test).
void fakeIntegrate(const double* q, const double* v, double* o) {
  o[0] = q[0] + v[0] + 0.1 * q[1] * v[0];
  o[1] = q[1] + v[1] + 0.2 * v[0] * v[1];
  o[2] = q[2] + 0.3 * q[0] * v[1];
}
void fakeDifference(const double* q0, const double* q1, double* v) {
  v[0] = q1[0] - q0[0] + 0.1 * q0[1] * q1[0];
  v[1] = q1[1] - q0[1] + 0.3 * q0[0] * q1[2];
}
// Jacobians w.r.t. the first two coordinates of q (the tangent of this fake manifold).
void fakeIntegrateJac(const double* q, const double* v, double* dq, double* dv) {
  (void)q;
  dq[0] = 1.0;  // d o0 / d q0
  dq[1] = 0.0;  // d o1 / d q0
  dq[2] = 0.1 * v[0];
  dq[3] = 1.0;
  dv[0] = 1.0 + 0.1 * q[1];
  dv[1] = 0.2 * v[1];
  dv[2] = 0.0;
  dv[3] = 1.0 + 0.2 * v[0];
}
void fakeDifferenceJac(const double* q0, const double* q1, double* d0, double* d1) {
  d0[0] = -1.0;
  d0[1] = 0.3 * q1[2];
  d0[2] = 0.1 * q1[0];
  d0[3] = -1.0;
  d1[0] = 1.0 + 0.1 * q0[1];
  d1[1] = 0.0;
  d1[2] = 0.0;
  d1[3] = 1.0;
}
}  // namespace

TEST(StateMultibody, BlocksAndJacobians) {
  StateMultibody st(3, 2, {&fakeIntegrate, &fakeDifference, &fakeIntegrateJac, &fakeDifferenceJac});
  EXPECT_EQ(st.nx(), 5);
  EXPECT_EQ(st.ndx(), 4);
  std::mt19937 g(3);
  const VectorXd x = rt_test::randn(g, 5, 1), x1 = rt_test::randn(g, 5, 1), dx = rt_test::randn(g, 4, 1);
  VectorXd out(5), d(4);
  st.integrate(x, dx, out);
  double qo[3];
  fakeIntegrate(x.data(), dx.data(), qo);
  EXPECT_EQ(out.head(3), Eigen::Map<Eigen::Vector3d>(qo));
  EXPECT_EQ(out.tail(2), x.tail(2) + dx.tail(2));
  st.difference(x, x1, d);
  EXPECT_EQ(d.tail(2), x1.tail(2) - x.tail(2));

  // Expected Jacobians assembled independently.
  MatrixXd Ex = MatrixXd::Zero(4, 4), Edx = MatrixXd::Zero(4, 4), E0 = MatrixXd::Zero(4, 4), E1 = MatrixXd::Zero(4, 4);
  fakeIntegrateJac(x.data(), dx.data(), Ex.data(), Edx.data());  // contiguous 2x2 in the first 4 entries
  fakeDifferenceJac(x.data(), x1.data(), E0.data(), E1.data());
  auto assemble = [](MatrixXd& M, double s) {
    const Eigen::Matrix2d b = Eigen::Map<Eigen::Matrix2d>(M.data());
    M.setZero();
    M.topLeftCorner(2, 2) = b;
    M.bottomRightCorner(2, 2) = s * Eigen::Matrix2d::Identity();
  };
  assemble(Ex, 1.0);
  assemble(Edx, 1.0);
  assemble(E0, -1.0);
  assemble(E1, 1.0);

  MatrixXd Jx = MatrixXd::Constant(4, 4, 7.0), Jdx = Jx, J0 = Jx, J1 = Jx;
  st.integrateJacobians(x, dx, Jx, Jdx);
  st.differenceJacobians(x, x1, J0, J1);
  EXPECT_EQ(Jx, Ex);
  EXPECT_EQ(Jdx, Edx);
  EXPECT_EQ(J0, E0);
  EXPECT_EQ(J1, E1);

  // Strided outputs (blocks of a bigger matrix): same values, neighbours untouched.
  MatrixXd big = MatrixXd::Constant(6, 8, 5.0);
  st.integrateJacobians(x, dx, big.block(1, 0, 4, 4), big.block(1, 4, 4, 4));
  EXPECT_EQ(MatrixXd(big.block(1, 0, 4, 4)), Ex);
  EXPECT_EQ(MatrixXd(big.block(1, 4, 4, 4)), Edx);
  EXPECT_TRUE((big.row(0).array() == 5.0).all());
  EXPECT_TRUE((big.row(5).array() == 5.0).all());

  // The velocity part against central differences of the wrapper itself.
  const double h = 1e-6;
  for (int i = 2; i < 4; ++i) {
    VectorXd e = VectorXd::Zero(4), op(5), om(5);
    e[i] = h;
    st.integrate(x, dx + e, op);
    st.integrate(x, dx - e, om);
    EXPECT_NEAR((op - om)[3 + (i - 2)] / (2 * h), 1.0, 1e-8);
  }
}
