// FDDP against the closed-form Riccati solution of a linear-quadratic problem.
#include <gtest/gtest.h>

#include "test_problems.hpp"

using namespace runtime;
using rt_test::LQProblem;

namespace {

SolverOptions exactOptions() {
  SolverOptions o;
  o.reg_init = 0;  // no Levenberg term on the first backward pass: the LQ step is exact
  return o;
}

double maxError(const SolverFDDP& s, const std::vector<VectorXd>& xs, const std::vector<VectorXd>& us) {
  double e = 0;
  for (std::size_t t = 0; t < xs.size(); ++t) e = std::max(e, (s.xs(int(t)) - xs[t]).lpNorm<Eigen::Infinity>());
  for (std::size_t t = 0; t < us.size(); ++t) e = std::max(e, (s.us(int(t)) - us[t]).lpNorm<Eigen::Infinity>());
  return e;
}

// Defects f(xs[t], us[t]) - xs[t+1] and x0 - xs[0], recomputed from the model matrices.
double maxDefect(const LQProblem& p, const SolverFDDP& s) {
  double e = (s.xs(0) - p.x0).lpNorm<Eigen::Infinity>();
  for (int t = 0; t < p.T; ++t)
    e = std::max(e, (p.A * s.xs(t) + p.B * s.us(t) + p.c - s.xs(t + 1)).lpNorm<Eigen::Infinity>());
  return e;
}

// The LQ problem with symmetric control limits at 0.4 times the unconstrained solution's largest
// control, so that they bind somewhere; *lim_out receives the limit.
LQProblem boxLQ(double* lim_out = nullptr) {
  LQProblem p = rt_test::makeLQ(6, 3, 40, 9);
  std::vector<VectorXd> xs_ref, us_ref;
  rt_test::riccati(p, xs_ref, us_ref);
  double umax = 0;
  for (auto& u : us_ref) umax = std::max(umax, u.lpNorm<Eigen::Infinity>());
  const double lim = 0.4 * umax;
  p.running->setControlLimits(VectorXd::Constant(p.m, -lim), VectorXd::Constant(p.m, lim));
  if (lim_out) *lim_out = lim;
  return p;
}

}  // namespace

TEST(LQ, OneIterationMatchesRiccatiFromFeasibleStart) {
  LQProblem p = rt_test::makeLQ(8, 3, 50);
  std::vector<VectorXd> xs_ref, us_ref;
  std::vector<MatrixXd> K_ref;
  rt_test::riccati(p, xs_ref, us_ref, &K_ref);

  SolverFDDP solver(p.problem, exactOptions());
  ASSERT_EQ(solver.setCandidate({}, {}), SolverStatus::Ok);
  ASSERT_EQ(solver.rollout(), SolverStatus::Ok);  // us = 0 rolled out: feasible
  const SolveResult r = solver.solve(10);
  EXPECT_EQ(r.status, SolverStatus::Converged) << toString(r.status);
  EXPECT_EQ(r.iterations, 1);
  ASSERT_GE(solver.statsCount(), 1);
  EXPECT_EQ(solver.stats(0).alpha, 1.0);
  const double err = maxError(solver, xs_ref, us_ref);
  std::printf("[ LQ ] max |xs - xs*|, |us - us*| after 1 iteration: %.3e\n", err);
  EXPECT_LT(err, 1e-9);
  double kerr = 0;
  for (int t = 0; t < p.T; ++t) kerr = std::max(kerr, (solver.K(t) - K_ref[t]).lpNorm<Eigen::Infinity>());
  std::printf("[ LQ ] max |K - K*| (gains at the solution, reg %.0e): %.3e\n", solver.regularization(), kerr);
  EXPECT_LT(kerr, 1e-6);
  // Cost of the Riccati trajectory equals the solver's.
  double cost_ref = 0;
  for (int t = 0; t < p.T; ++t)
    cost_ref += 0.5 * xs_ref[t].dot(p.Q * xs_ref[t]) + 0.5 * us_ref[t].dot(p.R * us_ref[t]) +
                xs_ref[t].dot(p.N * us_ref[t]) + p.q.dot(xs_ref[t]) + p.r.dot(us_ref[t]);
  cost_ref += 0.5 * xs_ref[p.T].dot(p.Qf * xs_ref[p.T]) + p.qf.dot(xs_ref[p.T]);
  EXPECT_NEAR(r.cost, cost_ref, 1e-9 * std::max(1.0, std::abs(cost_ref)));
}

TEST(LQ, GapsCloseFromInfeasibleStart) {
  LQProblem p = rt_test::makeLQ(8, 3, 50, 11);
  std::vector<VectorXd> xs_ref, us_ref;
  rt_test::riccati(p, xs_ref, us_ref);
  // Warm start that is not a rollout: random states and controls.
  std::mt19937 g(3);
  std::vector<VectorXd> xs0(p.T + 1), us0(p.T);
  for (auto& x : xs0) x = rt_test::randn(g, p.n, 1);
  for (auto& u : us0) u = rt_test::randn(g, p.m, 1);

  SolverFDDP solver(p.problem, exactOptions());
  ASSERT_EQ(solver.setCandidate(xs0, us0, false), SolverStatus::Ok);
  const SolveResult r = solver.solve(1);  // one full step, then the convergence test
  ASSERT_GE(solver.statsCount(), 1);
  EXPECT_GT(solver.stats(0).gap, 0.1);    // really started infeasible
  EXPECT_EQ(solver.stats(0).alpha, 1.0);
  EXPECT_TRUE(solver.isFeasible());
  const double defect = maxDefect(p, solver);
  const double err = maxError(solver, xs_ref, us_ref);
  std::printf("[ LQ ] infeasible start: initial gap %.3e, defect after 1 step %.3e, error %.3e\n",
              solver.stats(0).gap, defect, err);
  EXPECT_LT(defect, 1e-10);
  EXPECT_LT(err, 1e-9);
  EXPECT_EQ(r.status, SolverStatus::Converged);  // the second backward pass finds Qu = 0
}

TEST(LQ, BoxWithoutLimitsEqualsFDDP) {
  LQProblem p = rt_test::makeLQ(6, 2, 30, 5);
  SolverFDDP a(p.problem, exactOptions());
  SolverBoxFDDP b(p.problem, exactOptions());
  a.setCandidate({}, {});
  b.setCandidate({}, {});
  const auto ra = a.solve(5);
  const auto rb = b.solve(5);
  EXPECT_EQ(ra.status, SolverStatus::Converged);
  EXPECT_EQ(rb.status, SolverStatus::Converged);
  for (int t = 0; t < p.T; ++t) EXPECT_EQ((a.us(t) - b.us(t)).lpNorm<Eigen::Infinity>(), 0.0);
}

// Box-FDDP on the LQ problem with binding limits: the solution satisfies the limits exactly and
// the KKT conditions of the box-constrained problem, checked with an independent adjoint
// (costate) sweep: g_t = dJ/du_t = 0 on free controls, >= 0 at a lower bound, <= 0 at an upper.
TEST(LQ, BoxFDDPSatisfiesKKT) {
  double lim = 0;
  LQProblem p = boxLQ(&lim);

  SolverOptions o;
  SolverBoxFDDP solver(p.problem, o);
  solver.setCandidate({}, {});
  const SolveResult r = solver.solve(100);
  ASSERT_EQ(r.status, SolverStatus::Converged) << toString(r.status);
  // Adjoint sweep.
  VectorXd lam = p.Qf * solver.xs(p.T) + p.qf;
  int n_lower = 0, n_upper = 0, n_free = 0;
  double worst = 0;
  for (int t = p.T - 1; t >= 0; --t) {
    const VectorXd x = solver.xs(t), u = solver.us(t);
    const VectorXd gu = p.R * u + p.N.transpose() * x + p.r + p.B.transpose() * lam;
    for (int i = 0; i < p.m; ++i) {
      ASSERT_LE(u[i], lim);
      ASSERT_GE(u[i], -lim);
      if (u[i] == lim) {
        ++n_upper;
        worst = std::max(worst, gu[i]);  // must be <= 0
      } else if (u[i] == -lim) {
        ++n_lower;
        worst = std::max(worst, -gu[i]);
      } else {
        ++n_free;
        worst = std::max(worst, std::abs(gu[i]));
      }
    }
    lam = p.Q * x + p.N * u + p.q + p.A.transpose() * lam;
  }
  std::printf("[ LQ box ] %d iterations, %d at the lower bound, %d at the upper, %d free; KKT residual %.3e\n",
              r.iterations, n_lower, n_upper, n_free, worst);
  EXPECT_GT(n_lower + n_upper, 0);
  EXPECT_GT(n_free, 0);
  EXPECT_LT(worst, 1e-6);
  EXPECT_TRUE(std::isfinite(r.cost));
}

TEST(Solver, ShiftRotatesTheWarmStart) {
  LQProblem p = rt_test::makeLQ(4, 2, 10, 2);
  SolverFDDP s(p.problem, exactOptions());
  s.setCandidate({}, {});
  s.solve(3);
  std::vector<VectorXd> xs, us;
  for (int t = 0; t <= 10; ++t) xs.push_back(s.xs(t));
  for (int t = 0; t < 10; ++t) us.push_back(s.us(t));
  s.shift(2);
  for (int t = 0; t <= 8; ++t) EXPECT_EQ(s.xs(t), xs[t + 2]);
  for (int t = 0; t < 8; ++t) EXPECT_EQ(s.us(t), us[t + 2]);
  EXPECT_EQ(s.xs(9), xs[10]);
  EXPECT_EQ(s.xs(10), xs[10]);
  EXPECT_EQ(s.us(9), us[9]);
  EXPECT_FALSE(s.isFeasible());
  EXPECT_EQ(s.solve(5).status, SolverStatus::Converged);
}

TEST(Solver, DeadlineInThePastStopsWithFreshGains) {
  LQProblem p = rt_test::makeLQ(4, 2, 10, 2);
  SolverFDDP s(p.problem, exactOptions());
  s.setCandidate({}, {});
  const SolveResult r = s.solve(10, SolverFDDP::Clock::now());
  EXPECT_EQ(r.status, SolverStatus::DeadlineReached);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_GT(s.K(0).norm(), 0.0);  // the backward pass ran: gains about the warm start
}

TEST(Solver, IndefiniteQuuRaisesRegularisationWithoutThrowing) {
  LQProblem p = rt_test::makeLQ(4, 2, 10, 2);
  // Concave in u: Quu is indefinite on the first backward pass.
  auto bad = std::make_shared<ActionModelLQ>(p.A, p.B, p.c, p.Q, -MatrixXd::Identity(2, 2) * 5.0,
                                             MatrixXd::Zero(4, 2), p.q, p.r);
  for (int t = 0; t < 10; ++t) ASSERT_EQ(p.problem->setNode(t, bad), ProblemStatus::Ok);
  SolverOptions o;
  o.reg_max = 1e6;
  SolverFDDP s(p.problem, o);
  s.setCandidate({}, {});
  const SolveResult r = s.solve(20);
  EXPECT_NE(r.status, SolverStatus::Converged);
  EXPECT_NE(r.status, SolverStatus::NumericalFailure);
  EXPECT_GT(s.stats(0).backward_attempts, 1);
  EXPECT_GT(s.stats(0).reg, 1.0);
  std::printf("[ solver ] indefinite Quu: %s after %d iterations, first backward pass %d attempts (reg %.0e)\n",
              toString(r.status), r.iterations, s.stats(0).backward_attempts, s.stats(0).reg);
}

TEST(Solver, RejectsWrongWarmStartSizes) {
  LQProblem p = rt_test::makeLQ(4, 2, 10, 2);
  SolverFDDP s(p.problem);
  EXPECT_EQ(s.setCandidate(std::vector<VectorXd>(5, VectorXd::Zero(4)), {}), SolverStatus::InvalidArgument);
  EXPECT_EQ(s.setCandidate({}, std::vector<VectorXd>(10, VectorXd::Zero(3))), SolverStatus::InvalidArgument);
  EXPECT_EQ(p.problem->setHorizon(11), ProblemStatus::BadHorizon);
  EXPECT_EQ(p.problem->setHorizon(6), ProblemStatus::Ok);
  EXPECT_EQ(s.setCandidate({}, {}), SolverStatus::Ok);
  EXPECT_EQ(s.solve(5).status, SolverStatus::Converged);  // shorter horizon in the same buffers
}

// Nodes of different control sizes in one problem (an impact-like node with nu = 0, a node with
// nu = 1): FDDP against a Riccati recursion with per-node B_t, R_t, N_t, r_t.
TEST(LQ, VariableControlSizesMatchRiccati) {
  LQProblem p = rt_test::makeLQ(6, 3, 30, 23);
  std::vector<MatrixXd> B(p.T, p.B), R(p.T, p.R), N(p.T, p.N);
  std::vector<VectorXd> r(p.T, p.r);
  auto sized = [&](int t, int m) {
    B[t] = p.B.leftCols(m);
    R[t] = p.R.topLeftCorner(m, m);
    N[t] = p.N.leftCols(m);
    r[t] = p.r.head(m);
    return std::make_shared<ActionModelLQ>(p.A, B[t], p.c, p.Q, R[t], N[t], p.q, r[t]);
  };
  ASSERT_EQ(p.problem->setNode(10, sized(10, 0)), ProblemStatus::Ok);
  ASSERT_EQ(p.problem->setNode(11, sized(11, 1)), ProblemStatus::Ok);
  ASSERT_EQ(p.problem->setNode(20, sized(20, 0)), ProblemStatus::Ok);
  std::vector<VectorXd> xs, us;
  rt_test::riccati(p, B, R, N, r, xs, us);
  for (bool box : {false, true}) {
    std::unique_ptr<SolverFDDP> s = box ? std::make_unique<SolverBoxFDDP>(p.problem, exactOptions())
                                        : std::make_unique<SolverFDDP>(p.problem, exactOptions());
    ASSERT_EQ(s->setCandidate({}, {}), SolverStatus::Ok);
    const SolveResult res = s->solve(3);
    EXPECT_EQ(res.status, SolverStatus::Converged);
    EXPECT_EQ(s->us(10).size(), 0);
    EXPECT_EQ(s->us(11).size(), 1);
    const double err = maxError(*s, xs, us);
    std::printf("[ LQ ] nu = 3 / 0 / 1 nodes (%s): max error to the per-node Riccati solution %.3e\n",
                box ? "box-FDDP" : "FDDP", err);
    EXPECT_LT(err, 1e-9);
  }
}

// Box-FDDP's value-function Hessian, the short update Vxx = Qxx + Qxu K with Newton gains on the
// free controls only, against the cost-to-go Hessian of its own linear policy u = k + K x (the
// Joseph form, which holds for any gain) on the LQ problem with binding limits.
TEST(LQ, BoxValueHessianIsThatOfItsPolicy) {
  LQProblem p = boxLQ();

  SolverOptions o = exactOptions();
  o.reg_min = 0;
  SolverBoxFDDP solver(p.problem, o);
  solver.setCandidate({}, {});
  ASSERT_EQ(solver.solve(100).status, SolverStatus::Converged);
  MatrixXd P = p.Qf;
  double worst = 0;
  int clamped_nodes = 0;
  for (int t = p.T - 1; t >= 0; --t) {
    const MatrixXd K = solver.K(t);
    if ((K.rowwise().norm().array() == 0).any()) ++clamped_nodes;
    const MatrixXd Acl = p.A + p.B * K;
    P = (p.Q + p.N * K + K.transpose() * p.N.transpose() + K.transpose() * p.R * K + Acl.transpose() * P * Acl).eval();
    worst = std::max(worst, (P - solver.Vxx(t)).norm() / P.norm());
  }
  EXPECT_GT(clamped_nodes, 0) << "no limit binds: the test checks nothing box-specific";
  EXPECT_LT(worst, 1e-10);
}
