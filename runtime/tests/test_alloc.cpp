// Zero heap allocation in solve(): a malloc/operator new counting hook over 1,000 warm-started
// solves after a warm-up, with one and two threads, FDDP and box-FDDP, with node re-binding
// (an nu = 0 node swapped in and out) and receding-horizon shifts. This target and
// runtime_core_nomalloc are built with EIGEN_RUNTIME_NO_MALLOC and -UNDEBUG, and Eigen's guard is
// switched off (set_is_malloc_allowed(false)) around the hot loops as a second line of defence.
#include <gtest/gtest.h>

#include <cstdlib>

#include "no_malloc_scope.hpp"
#include "test_problems.hpp"

namespace {

using namespace runtime;

// LQ problem with node 20 toggled between an nu = 3 model and an nu = 0 (impact-like) model.
long lqReplans(int threads, bool box, int n, int m, int T, int replans, int iters) {
  auto p = rt_test::makeLQ(n, m, T, 17);
  const auto impact = std::make_shared<ActionModelLQ>(p.A, MatrixXd::Zero(n, 0), p.c, p.Q, MatrixXd::Zero(0, 0),
                                                      MatrixXd::Zero(n, 0), p.q, VectorXd::Zero(0));
  if (box) p.running->setControlLimits(VectorXd::Constant(m, -0.3), VectorXd::Constant(m, 0.3));
  SolverOptions o;
  o.threads = threads;
  std::unique_ptr<SolverFDDP> s = box ? std::make_unique<SolverBoxFDDP>(p.problem, o)
                                      : std::make_unique<SolverFDDP>(p.problem, o);
  s->setCandidate({}, {});
  std::mt19937 g(2);
  std::vector<VectorXd> x0s(64);
  for (auto& x : x0s) x = p.x0 + 0.05 * rt_test::randn(g, n, 1);
  const std::shared_ptr<const ActionModel> nominal = p.running;
  const std::shared_ptr<const ActionModel> impact_c = impact;
  auto replan = [&](int i) {
    p.problem->setX0(x0s[i % 64]);
    p.problem->setNode(20, (i % 2) ? impact_c : nominal);
    s->shift(1);
    const SolveResult r = s->solve(iters);
    return r.status;
  };
  for (int i = 0; i < 5; ++i) replan(i);  // warm-up
  int bad = 0;
  long allocs = 0;
  {
    test_support::NoMallocScope c;
    for (int i = 0; i < replans; ++i) {
      const SolverStatus st = replan(i);
      if (st == SolverStatus::NumericalFailure || st == SolverStatus::InvalidArgument) ++bad;
    }
    allocs = c.count();
  }
  EXPECT_EQ(bad, 0);
  return allocs;
}

long pendulumReplans(int threads, bool box, int replans) {
  auto p = rt_test::makePendulum(100, 0.02, box ? 3.0 : -1.0);
  SolverOptions o;
  o.threads = threads;
  std::unique_ptr<SolverFDDP> s = box ? std::make_unique<SolverBoxFDDP>(p.problem, o)
                                      : std::make_unique<SolverFDDP>(p.problem, o);
  s->setCandidate({}, {});
  s->rollout();
  s->solve(200);  // warm-up: a converged swing-up
  long allocs = 0;
  {
    test_support::NoMallocScope c;
    for (int i = 0; i < replans; ++i) {
      s->shift(1);
      s->solve(3);
    }
    allocs = c.count();
  }
  return allocs;
}

// Structured [Fx Fu] at TALOS sizes (nv = 38, nu = 32, nb = 6).
long structuredReplans(int threads, int replans) {
  const int nv = 38, nu = 32, T = 100;
  auto m = std::make_shared<rt_test::StructuredAffine>(nv, nu, 6, true, 3);
  m->poison_ = false;
  auto term = std::make_shared<ActionModelLQ>(MatrixXd::Identity(2 * nv, 2 * nv), VectorXd::Ones(2 * nv));
  auto problem = std::make_shared<ShootingProblem>(VectorXd::Zero(2 * nv),
                                                   std::vector<std::shared_ptr<const ActionModel>>(T, m), term);
  SolverOptions o;
  o.threads = threads;
  SolverFDDP s(problem, o);
  s.setCandidate({}, {});
  for (int i = 0; i < 3; ++i) s.solve(2);
  long allocs = 0;
  {
    test_support::NoMallocScope c;
    for (int i = 0; i < replans; ++i) {
      s.shift(1);
      s.solve(2);
    }
    allocs = c.count();
  }
  return allocs;
}

}  // namespace

TEST(Alloc, HookIsLive) {
  test_support::NoMallocScope c;
  Eigen::internal::set_is_malloc_allowed(true);
  // Stores through a volatile sink keep the compiler from eliding the allocation pairs.
  static void* volatile sink;
  std::vector<int>* v = new std::vector<int>(100);
  sink = v;
  sink = v->data();
  delete v;
  void* q = std::malloc(10);
  sink = q;
  std::free(q);
  static_cast<void>(sink);
  EXPECT_GE(c.count(), 3);  // the counter sees operator new and malloc
}

TEST(AllocDeathTest, EigenGuardIsLive) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd m(50, 50);
        m.setZero();
      },
      "heap allocation is forbidden");
}

TEST(Alloc, LQFDDPOneThread) {
  const long a = lqReplans(1, false, 8, 3, 50, 1000, 3);
  std::printf("[ alloc ] LQ FDDP, 1 thread, 1000 replans: %ld allocations\n", a);
  EXPECT_EQ(a, 0);
}

TEST(Alloc, LQFDDPTwoThreads) {
  const long a = lqReplans(2, false, 8, 3, 50, 1000, 3);
  std::printf("[ alloc ] LQ FDDP, 2 threads, 1000 replans: %ld allocations\n", a);
  EXPECT_EQ(a, 0);
}

TEST(Alloc, LQBoxFDDPTwoThreads) {
  const long a = lqReplans(2, true, 8, 3, 50, 1000, 3);
  std::printf("[ alloc ] LQ box-FDDP, 2 threads, 1000 replans: %ld allocations\n", a);
  EXPECT_EQ(a, 0);
}

TEST(Alloc, PendulumFDDPAndBoxTwoThreads) {
  const long a = pendulumReplans(2, false, 1000);
  const long b = pendulumReplans(2, true, 1000);
  std::printf("[ alloc ] pendulum FDDP / box-FDDP, 2 threads, 1000 replans: %ld / %ld allocations\n", a, b);
  EXPECT_EQ(a, 0);
  EXPECT_EQ(b, 0);
}

// TALOS sizes (ndx = 76, nu = 32, T = 100): Eigen's GEMM blocking buffers go on the stack only
// below EIGEN_STACK_ALLOCATION_LIMIT, so check the real sizes too (fewer replans: ~10 ms each here).
TEST(Alloc, TalosSizedTwoThreads) {
  const long a = lqReplans(2, false, 76, 32, 100, 20, 2);
  const long b = lqReplans(2, true, 76, 32, 100, 20, 2);
  std::printf("[ alloc ] TALOS-sized LQ (76/32/100), 2 threads, 20 replans: FDDP %ld, box-FDDP %ld allocations\n", a, b);
  EXPECT_EQ(a, 0);
  EXPECT_EQ(b, 0);
}

TEST(Alloc, StructuredTalosSizedTwoThreads) {
  const long a = structuredReplans(2, 20);
  std::printf("[ alloc ] structured [Fx Fu], TALOS sizes, 2 threads, 20 replans: %ld allocations\n", a);
  EXPECT_EQ(a, 0);
}
