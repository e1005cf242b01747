// The line search's alpha_growth on the TALOS reach problem (the benchmark's), whose first steps
// from half_sitting are short (1/4 or 1/2): with alpha_growth 2, after an accepted step alpha the
// next search starts at min(1, 2 alpha), so each accepted step is that start halved once per
// rejected trial.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/fddp.hpp"
#include "talos_problem.hpp"

using namespace runtime;

TEST(LineSearch, WithAlphaGrowthTheSearchStartsAtTwiceTheLastStep) {
  const rt_talos::Talos t;
  auto p = rt_talos::makeReachProblem(t, 100, 0.01);
  SolverOptions o;
  o.alpha_growth = 2.0;
  SolverFDDP solver(p.problem, o);
  solver.setCandidate(std::vector<VectorXd>(101, p.x0), std::vector<VectorXd>(100, p.u0), true);
  const SolveResult r = solver.solve(15);
  int short_steps = 0;
  double start = 1.0;
  for (int i = 0; i < solver.statsCount(); ++i) {
    const IterationStats& s = solver.stats(i);
    if (s.line_search_trials == 0) continue;  // converged before its line search
    if (!s.accepted) {
      start = 1.0;
      continue;
    }
    EXPECT_EQ(s.alpha, std::ldexp(start, 1 - s.line_search_trials)) << "iteration " << i;
    short_steps += s.alpha < 1.0;
    start = std::min(1.0, 2.0 * s.alpha);
  }
  EXPECT_GT(short_steps, 0) << "every step was full: the test checks nothing";
  EXPECT_LT(r.cost, solver.stats(0).cost);
}
