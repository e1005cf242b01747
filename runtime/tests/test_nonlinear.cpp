// FDDP and box-FDDP on a nonlinear problem with a non-Euclidean state: pendulum swing-up on
// S^1 x R (nx = 3, ndx = 2).
#include <gtest/gtest.h>

#include "test_problems.hpp"

using namespace runtime;

namespace {
double angleOf(const VectorXd& x) { return std::atan2(x[1], x[0]); }
}  // namespace

TEST(Pendulum, FDDPSwingUpConvergesWithMonotoneCost) {
  auto p = rt_test::makePendulum(100, 0.02);
  SolverOptions o;
  o.stats_capacity = 500;
  SolverFDDP solver(p.problem, o);
  solver.setCandidate({}, {});
  ASSERT_EQ(solver.rollout(), SolverStatus::Ok);  // feasible start: hanging, u = 0
  const SolveResult r = solver.solve(300);
  ASSERT_EQ(r.status, SolverStatus::Converged) << toString(r.status);
  std::printf("[ pendulum ] FDDP: %d iterations, cost %.6f, final angle %.4f rad, %.3f ms\n", r.iterations, r.cost,
              angleOf(solver.xs(100)), 1e3 * r.t_total);
  EXPECT_NEAR(std::abs(angleOf(solver.xs(100))), M_PI, 0.05);
  // Feasible from the start, so every accepted step lowers the cost.
  for (int i = 1; i < solver.statsCount(); ++i) EXPECT_LE(solver.stats(i).cost, solver.stats(i - 1).cost) << i;
  EXPECT_LE(r.cost, solver.stats(0).cost);
}

TEST(Pendulum, FDDPFromInfeasibleGuessConverges) {
  auto p = rt_test::makePendulum(100, 0.02);
  SolverFDDP solver(p.problem);
  // States interpolated from hanging to upright: far from any rollout.
  std::vector<VectorXd> xs(101, VectorXd(3));
  for (int t = 0; t <= 100; ++t) {
    const double th = M_PI * t / 100.0;
    xs[t] << std::cos(th), std::sin(th), M_PI / 2.0;
  }
  solver.setCandidate(xs, {}, false);
  const SolveResult r = solver.solve(300);
  ASSERT_EQ(r.status, SolverStatus::Converged) << toString(r.status);
  EXPECT_TRUE(r.feasible);
  EXPECT_GT(solver.stats(0).gap, 0.01);
  EXPECT_NEAR(std::abs(angleOf(solver.xs(100))), M_PI, 0.05);
  std::printf("[ pendulum ] FDDP from an infeasible guess: %d iterations, cost %.6f, initial gap %.3f\n",
              r.iterations, r.cost, solver.stats(0).gap);
}

TEST(Pendulum, BoxFDDPRespectsLimitsAndSaturates) {
  const double ulim = 3.0;  // gravity needs 9.81 to hold it horizontal: the swing-up must pump
  auto p = rt_test::makePendulum(250, 0.02, ulim);  // 5 s: time for about two pumps
  SolverOptions o;
  o.stats_capacity = 1000;
  SolverBoxFDDP solver(p.problem, o);
  solver.setCandidate({}, {});
  solver.rollout();
  const SolveResult r = solver.solve(500);
  ASSERT_EQ(r.status, SolverStatus::Converged) << toString(r.status);
  int saturated = 0, sign_changes = 0;
  double prev = 0;
  for (int t = 0; t < 250; ++t) {
    const double u = solver.us(t)[0];
    ASSERT_LE(std::abs(u), ulim);  // exactly within the limits
    if (std::abs(u) == ulim) {
      ++saturated;
      if (prev != 0 && u * prev < 0) ++sign_changes;
      prev = u;
    }
  }
  // Clamped controls get no feedback: K rows are zero there.
  int clamped = 0;
  for (int t = 0; t < 250; ++t)
    if (std::abs(solver.us(t)[0]) == ulim) {
      // at the bound and pushed outwards by Qu: clamped
      const double qu = solver.Qu(t)[0];
      if ((solver.us(t)[0] > 0 && qu < 0) || (solver.us(t)[0] < 0 && qu > 0)) {
        ++clamped;
        EXPECT_EQ(solver.K(t).norm(), 0.0);
      }
    }
  EXPECT_GT(clamped, 0) << "no node was clamped: the feedback check above did not run";
  std::printf("[ pendulum ] box-FDDP |u| <= %.1f: %d iterations, cost %.4f, %d/250 nodes saturated, %d bang-bang "
              "switches, final angle %.4f\n",
              ulim, r.iterations, r.cost, saturated, sign_changes, angleOf(solver.xs(250)));
  EXPECT_GT(saturated, 30);      // torque-limited swing-up saturates
  EXPECT_GE(sign_changes, 1);    // and pumps: at least one switch between the bounds
  EXPECT_NEAR(std::abs(angleOf(solver.xs(250))), M_PI, 0.1);
  for (int i = 1; i < solver.statsCount(); ++i) EXPECT_LE(solver.stats(i).cost, solver.stats(i - 1).cost) << i;
}

TEST(Pendulum, WithoutTheFinalBackwardPassTheStepIsTheSameAndTheGainsArePrevious) {
  // Three iterations with the final backward pass and three without it: the same iterates
  // (xs, us); the gains without it are those of the iterate before the last step.
  auto p = rt_test::makePendulum(100, 0.02);
  SolverFDDP exact(p.problem);
  exact.setCandidate({}, {});
  const SolveResult r2 = exact.solve(2);
  ASSERT_EQ(r2.status, SolverStatus::MaxIterations);
  const MatrixXd K_before_last_step = exact.K(10);
  exact.setCandidate({}, {});
  ASSERT_EQ(exact.solve(3).status, SolverStatus::MaxIterations);

  SolverOptions o;
  o.final_backward = false;
  SolverFDDP fast(p.problem, o);
  fast.setCandidate({}, {});
  const SolveResult r = fast.solve(3);
  ASSERT_EQ(r.status, SolverStatus::MaxIterations);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_EQ(fast.statsCount(), 3);  // exact ran a fourth (evaluation and backward pass only)
  for (int t = 0; t <= 100; ++t) EXPECT_EQ(fast.xs(t), exact.xs(t)) << t;
  for (int t = 0; t < 100; ++t) EXPECT_EQ(fast.us(t), exact.us(t)) << t;
  EXPECT_GT((exact.K(10) - K_before_last_step).norm(), 1e-9);  // the gains do change per step
  EXPECT_EQ(fast.K(10), K_before_last_step);
}

TEST(LineSearch, AGapClosingStepMayLoseAtMostTwiceThePredictedCost) {
  const SolverOptions o;  // th_acceptnegstep 2, th_acceptstep 0.1
  EXPECT_TRUE(acceptsStep(o, -15.0, -10.0, -5.0));   // lost 15, 10 predicted
  EXPECT_FALSE(acceptsStep(o, -25.0, -10.0, -5.0));  // lost more than twice the prediction
  EXPECT_FALSE(acceptsStep(o, -1e44, -10.0, -1e30)); // a blown-up rollout, whatever d1 says
  EXPECT_TRUE(acceptsStep(o, 2.0, 10.0, 8.0));       // a descent step gaining a fifth of its prediction
  EXPECT_FALSE(acceptsStep(o, 0.5, 10.0, 8.0));      // gaining a twentieth
  EXPECT_FALSE(acceptsStep(o, -1.0, 10.0, -1e3));    // a large negative d1 is no negligible gradient
  EXPECT_TRUE(acceptsStep(o, -1e-9, 1e-14, 1e-13));  // a negligible gradient accepts anything
}
