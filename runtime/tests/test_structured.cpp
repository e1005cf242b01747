// The structured backward pass (ActionData::structured: [Fx Fu] = [[Jq,0,0] + dt Jw D; D])
// against the dense one on the same problem: an affine model whose Jacobians have that structure
// (random D, free-flyer-like 6 x 6 blocks Aq, Aw), solved both ways.
#include <gtest/gtest.h>

#include "test_problems.hpp"

using namespace runtime;

TEST(Structured, ExpandMatchesDefinition) {
  const int nv = 7, nu = 3, nb = 6, n = 2 * nv, nz = n + nu;
  std::mt19937 g(9);
  ActionData d(n, n, nu);
  d.nb = nb;
  d.dt = 0.01;
  d.D() = rt_test::randn(g, nv, nz);
  d.Aq() = rt_test::randn(g, nb, nb);
  d.Aw() = rt_test::randn(g, nb, nb);
  d.expandStructure();
  MatrixXd Jq = MatrixXd::Identity(nv, nv), Jw = MatrixXd::Identity(nv, nv);
  Jq.topLeftCorner(nb, nb) = d.Aq();
  Jw.topLeftCorner(nb, nb) = d.Aw();
  MatrixXd F(n, nz);
  F.topRows(nv) = d.dt * Jw * d.D();
  F.topLeftCorner(nv, nv) += Jq;
  F.bottomRows(nv) = d.D();
  EXPECT_LT((MatrixXd(d.Fxu()) - F).lpNorm<Eigen::Infinity>(), 1e-15);
}

TEST(Structured, BackwardPassMatchesDense) {
  for (int nb : {0, 6}) {
    const int nv = 12, nu = 6, T = 20;
    auto dense_m = std::make_shared<rt_test::StructuredAffine>(nv, nu, nb, false, 5);
    auto struct_m = std::make_shared<rt_test::StructuredAffine>(nv, nu, nb, true, 5);
    MatrixXd Qf = MatrixXd::Identity(2 * nv, 2 * nv);
    auto term = std::make_shared<ActionModelLQ>(Qf, VectorXd::Ones(2 * nv));
    const VectorXd x0 = VectorXd::LinSpaced(2 * nv, -1.0, 1.0);
    auto pd = std::make_shared<ShootingProblem>(x0, std::vector<std::shared_ptr<const ActionModel>>(T, dense_m), term);
    auto ps = std::make_shared<ShootingProblem>(x0, std::vector<std::shared_ptr<const ActionModel>>(T, struct_m), term);
    SolverOptions o;
    o.reg_init = 0;
    SolverFDDP sd(pd, o), ss(ps, o);
    sd.setCandidate({}, {});
    ss.setCandidate({}, {});
    const auto rd = sd.solve(1);
    const auto rs = ss.solve(1);
    EXPECT_EQ(rd.status, rs.status);
    double e_u = 0, e_K = 0, e_V = 0;
    for (int t = 0; t < T; ++t) {
      e_u = std::max(e_u, (sd.us(t) - ss.us(t)).lpNorm<Eigen::Infinity>());
      e_K = std::max(e_K, (sd.K(t) - ss.K(t)).lpNorm<Eigen::Infinity>() / std::max(1.0, sd.K(t).lpNorm<Eigen::Infinity>()));
      e_V = std::max(e_V, (sd.Vxx(t) - ss.Vxx(t)).lpNorm<Eigen::Infinity>() / std::max(1.0, sd.Vxx(t).lpNorm<Eigen::Infinity>()));
    }
    std::printf("[ structured ] nb = %d: max |du| %.2e, rel |dK| %.2e, rel |dVxx| %.2e\n", nb, e_u, e_K, e_V);
    EXPECT_LT(e_u, 1e-10);
    EXPECT_LT(e_K, 1e-10);
    EXPECT_LT(e_V, 1e-10);
  }
}
