// The projected-Newton box QP against the KKT conditions on random problems.
#include <gtest/gtest.h>

#include <random>

#include "runtime/boxqp.hpp"
#include "test_problems.hpp"

using namespace runtime;

TEST(BoxQP, RandomProblemsSatisfyKKT) {
  std::mt19937 g(1);
  BoxQP qp(12);
  int clamped_total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 12;
    const MatrixXd W = rt_test::randn(g, n, n);
    const MatrixXd H = W * W.transpose() + 0.1 * MatrixXd::Identity(n, n);
    const VectorXd q = 3.0 * rt_test::randn(g, n, 1);
    const VectorXd lb = -VectorXd::Constant(n, 1.0) - 0.5 * rt_test::randn(g, n, 1).cwiseAbs();
    const VectorXd ub = VectorXd::Constant(n, 1.0) + 0.5 * rt_test::randn(g, n, 1).cwiseAbs();
    VectorXd x = VectorXd::Zero(n);
    const BoxQPStatus st = qp.solve(H, q, lb, ub, x);
    ASSERT_NE(st, BoxQPStatus::NotPositiveDefinite);
    const VectorXd grad = H * x + q;
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(x[i], lb[i]);
      ASSERT_LE(x[i], ub[i]);
      if (x[i] == lb[i]) {
        EXPECT_GE(grad[i], -1e-8);
        ++clamped_total;
      } else if (x[i] == ub[i]) {
        EXPECT_LE(grad[i], 1e-8);
        ++clamped_total;
      } else {
        EXPECT_NEAR(grad[i], 0.0, 1e-8) << "trial " << trial << " status " << int(st) << " iters " << qp.iterations();
      }
    }
  }
  EXPECT_GT(clamped_total, 50);  // the test exercises the clamped set
}

TEST(BoxQP, UnconstrainedIsNewtonStep) {
  BoxQP qp(3);
  Eigen::Matrix3d H;
  H << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 2;
  const Eigen::Vector3d q(1, -2, 0.5);
  VectorXd x = VectorXd::Zero(3);
  const VectorXd inf = VectorXd::Constant(3, 1e300);
  EXPECT_EQ(qp.solve(H, q, -inf, inf, x), BoxQPStatus::Converged);
  EXPECT_LT((x - H.ldlt().solve(-q)).norm(), 1e-12);
  EXPECT_EQ(qp.nFree(), 3);
}
