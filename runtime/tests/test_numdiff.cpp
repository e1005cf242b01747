// The test models' analytic derivatives against finite differences on the manifold (so that
// the solver tests rest on correct models), and the checker itself catches a wrong derivative.
#include <gtest/gtest.h>

#include "runtime/numdiff.hpp"
#include "test_problems.hpp"

using namespace runtime;

TEST(NumDiff, PendulumModels) {
  auto p = rt_test::makePendulum(10, 0.02);
  std::mt19937 g(4);
  for (int trial = 0; trial < 20; ++trial) {
    const double th = 6.0 * ((trial + 0.5) / 20.0) - 3.0;  // avoids th = 0, where the residual wraps
    VectorXd x(3), u(1);
    x << std::cos(th), std::sin(th), 2.0 * std::sin(3.0 * trial);
    u << std::cos(1.7 * trial);
    const auto er = checkDerivatives(*p.running, x, u);
    EXPECT_LT(er.Fx, 1e-7) << trial;
    EXPECT_LT(er.Fu, 1e-7) << trial;
    EXPECT_LT(er.Lx, 1e-6) << trial;
    EXPECT_LT(er.Lu, 1e-6) << trial;
    const auto et = checkDerivatives(*p.terminal, x, VectorXd::Zero(0));
    EXPECT_LT(et.max(), 1e-5) << trial;
  }
}

TEST(NumDiff, LQModelAndCheckerNotVacuous) {
  auto p = rt_test::makeLQ(6, 3, 5, 13);
  std::mt19937 g(8);
  const VectorXd x = rt_test::randn(g, 6, 1), u = rt_test::randn(g, 3, 1);
  EXPECT_LT(checkDerivatives(*p.running, x, u).max(), 1e-7);
  EXPECT_LT(checkDerivatives(*p.terminal, x, VectorXd::Zero(0)).max(), 1e-7);
  // A model whose calcDiff is wrong in one entry of Fu is caught.
  struct Corrupted final : ActionModel {
    std::shared_ptr<const ActionModel> m;
    explicit Corrupted(std::shared_ptr<const ActionModel> base) : ActionModel(base->statePtr(), base->nu()), m(base) {}
    void calc(ActionData& d, ConstVecRef x, ConstVecRef u) const override { m->calc(d, x, u); }
    void calcDiff(ActionData& d, ConstVecRef x, ConstVecRef u) const override {
      m->calcDiff(d, x, u);
      d.Fu()(0, 0) += 1e-3;
    }
  };
  const Corrupted bad(p.running);
  const auto e = checkDerivatives(bad, x, u);
  EXPECT_GT(e.Fu, 1e-4);
  EXPECT_LT(e.Fx, 1e-7);
}
