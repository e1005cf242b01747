// StateMultibody bound to the generated TALOS configuration kernels: integrate / difference
// round trip and all four Jacobians against central differences on the manifold (perturbations
// through integrate, errors measured through difference at a common point).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "robots/talos/kernels.hpp"
#include "runtime/state_multibody.hpp"

using namespace runtime;

TEST(TalosState, RoundTripAndJacobians) {
  namespace T = robots::talos;
  StateMultibody st(T::nq, T::nv, {&T::integrate, &T::difference, &T::integrate_jacobians, &T::difference_jacobians});
  std::mt19937 g(1); std::normal_distribution<double> nd;
  double worst_rt = 0, worst_J = 0;
  for (int trial = 0; trial < 20; ++trial) {
    VectorXd x(st.nx()), dx(st.ndx()), x1(st.nx()), back(st.ndx());
    for (int i = 0; i < st.nx(); ++i) x[i] = 0.5 * nd(g);
    x.segment(3, 4).normalize();
    for (int i = 0; i < st.ndx(); ++i) dx[i] = 0.3 * nd(g);
    st.integrate(x, dx, x1);
    st.difference(x, x1, back);
    worst_rt = std::max(worst_rt, (back - dx).lpNorm<Eigen::Infinity>());
    MatrixXd Jx(76, 76), Jdx(76, 76), J0(76, 76), J1(76, 76);
    st.integrateJacobians(x, dx, Jx, Jdx);
    st.differenceJacobians(x, x1, J0, J1);
    const double h = 1e-6;
    for (int i = 0; i < 76; ++i) {
      VectorXd e = VectorXd::Zero(76); e[i] = h;
      VectorXd xp(77), xm(77), d(76), xe(77);
      // d(x (+) (dx + h e)) ⊖ x1 / h  vs Jdx e
      st.integrate(x, dx + e, xp); st.integrate(x, dx - e, xm);
      VectorXd dp(76), dm(76); st.difference(x1, xp, dp); st.difference(x1, xm, dm);
      worst_J = std::max(worst_J, ((dp - dm) / (2 * h) - Jdx.col(i)).lpNorm<Eigen::Infinity>());
      // d((x (+) h e) (+) dx) ⊖ x1 / h vs Jx e
      st.integrate(x, e, xe); st.integrate(xe, dx, xp); st.integrate(x, -e, xe); st.integrate(xe, dx, xm);
      st.difference(x1, xp, dp); st.difference(x1, xm, dm);
      worst_J = std::max(worst_J, ((dp - dm) / (2 * h) - Jx.col(i)).lpNorm<Eigen::Infinity>());
      // d(x1 ⊖ (x (+) h e)) vs J0 e
      st.integrate(x, e, xp); st.integrate(x, -e, xm);
      st.difference(xp, x1, dp); st.difference(xm, x1, dm);
      worst_J = std::max(worst_J, ((dp - dm) / (2 * h) - J0.col(i)).lpNorm<Eigen::Infinity>());
      st.integrate(x1, e, xp); st.integrate(x1, -e, xm);
      st.difference(x, xp, dp); st.difference(x, xm, dm);
      worst_J = std::max(worst_J, ((dp - dm) / (2 * h) - J1.col(i)).lpNorm<Eigen::Infinity>());
    }
  }
  std::printf("[ talos ] StateMultibody: max |difference(x, integrate(x, dx)) - dx| = %.2e, max Jacobian FD error = %.2e\n", worst_rt, worst_J);
  EXPECT_LT(worst_rt, 1e-12);
  // The precondition of ActionData::structured (nb = 6): the configuration Jacobians are the
  // identity outside their leading 6 x 6 (free-flyer) block.
  {
    VectorXd q(T::nq), w(T::nv);
    for (int i = 0; i < T::nq; ++i) q[i] = 0.5 * nd(g);
    q.segment(3, 4).normalize();
    for (int i = 0; i < T::nv; ++i) w[i] = 0.3 * nd(g);
    MatrixXd Jq(T::nv, T::nv), Jw(T::nv, T::nv);
    T::integrate_jacobians(q.data(), w.data(), Jq.data(), Jw.data());
    for (MatrixXd* J : {&Jq, &Jw}) {
      MatrixXd R = *J - MatrixXd::Identity(T::nv, T::nv);
      R.topLeftCorner(6, 6).setZero();
      EXPECT_EQ(R.lpNorm<Eigen::Infinity>(), 0.0);
      EXPECT_GT((J->topLeftCorner(6, 6) - MatrixXd::Identity(6, 6)).norm(), 1e-3);  // not vacuous
    }
  }
  EXPECT_LT(worst_J, 1e-7);
}
