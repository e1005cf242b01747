// The thread pool and the 2-thread calc/calcDiff: bit-identical to one thread.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>

#include "runtime/thread_pool.hpp"
#include "test_problems.hpp"

using namespace runtime;

namespace {
bool sameBits(const Eigen::Ref<const MatrixXd>& a, const Eigen::Ref<const MatrixXd>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      {
        const double x = a.coeff(i, j), y = b.coeff(i, j);
        if (std::memcmp(&x, &y, sizeof(double)) != 0) return false;
      }
  return true;
}
}  // namespace

TEST(ThreadPool, EveryItemOnceOverManyRounds) {
  ThreadPool pool(2);
  EXPECT_EQ(pool.threads(), 2);
  std::vector<int> hits(257, 0);
  for (int round = 0; round < 2000; ++round) {
    const int n = 1 + round % 257;
    auto f = [&](int i) { hits[i] += 1; };
    pool.parallelFor(n, f);
    for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i], 1) << "round " << round << " item " << i;
    std::fill(hits.begin(), hits.begin() + n, 0);
  }
}

TEST(ThreadPool, BothThreadsTakePart) {
  ThreadPool pool(2);
  std::atomic<int> other{0};
  const auto self = std::this_thread::get_id();
  for (int round = 0; round < 200 && other.load() == 0; ++round) {
    auto f = [&](int) {
      if (std::this_thread::get_id() != self) other.fetch_add(1);
      volatile double s = 0;
      for (int k = 0; k < 20000; ++k) s = s + k;
    };
    pool.parallelFor(64, f);
  }
  EXPECT_GT(other.load(), 0);
}

TEST(Threads, CalcDiffBitIdentical) {
  auto a = rt_test::makeLQ(20, 6, 60, 21);
  auto b = rt_test::makeLQ(20, 6, 60, 21);
  std::mt19937 g(5);
  std::vector<VectorXd> xs(61), us(60);
  for (auto& x : xs) x = rt_test::randn(g, 20, 1);
  for (auto& u : us) {
    u = VectorXd::Zero(7);
    u.head(6) = rt_test::randn(g, 6, 1);
  }
  ThreadPool p1(1), p2(2);
  const double c1 = a.problem->evaluate(xs, us, p1, EvalMode::CalcDiff);
  const double c2 = b.problem->evaluate(xs, us, p2, EvalMode::CalcDiff);
  EXPECT_EQ(std::memcmp(&c1, &c2, sizeof c1), 0);
  for (int t = 0; t < 60; ++t) {
    const ActionData& d1 = a.problem->runningData(t);
    const ActionData& d2 = b.problem->runningData(t);
    ASSERT_TRUE(sameBits(d1.xnext, d2.xnext) && sameBits(d1.Fxu(), d2.Fxu()) && sameBits(d1.Lz(), d2.Lz()) &&
                sameBits(d1.Lxx(), d2.Lxx()) && sameBits(d1.Luu(), d2.Luu()) && sameBits(d1.Lxu(), d2.Lxu()))
        << "node " << t;
  }
}

TEST(Threads, SolveBitIdenticalOneVsTwoThreads) {
  for (bool box : {false, true}) {
    auto p1 = rt_test::makePendulum(120, 0.02, box ? 3.0 : -1.0);
    auto p2 = rt_test::makePendulum(120, 0.02, box ? 3.0 : -1.0);
    SolverOptions o1, o2;
    o1.threads = 1;
    o2.threads = 2;
    std::unique_ptr<SolverFDDP> s1, s2;
    if (box) {
      s1 = std::make_unique<SolverBoxFDDP>(p1.problem, o1);
      s2 = std::make_unique<SolverBoxFDDP>(p2.problem, o2);
    } else {
      s1 = std::make_unique<SolverFDDP>(p1.problem, o1);
      s2 = std::make_unique<SolverFDDP>(p2.problem, o2);
    }
    s1->setCandidate({}, {});
    s2->setCandidate({}, {});
    const auto r1 = s1->solve(200);
    const auto r2 = s2->solve(200);
    EXPECT_EQ(r1.status, r2.status);
    EXPECT_EQ(r1.iterations, r2.iterations);
    EXPECT_EQ(std::memcmp(&r1.cost, &r2.cost, sizeof(double)), 0);
    for (int t = 0; t < 120; ++t) {
      ASSERT_TRUE(sameBits(s1->xs(t), s2->xs(t))) << t;
      ASSERT_TRUE(sameBits(s1->us(t), s2->us(t))) << t;
      ASSERT_TRUE(sameBits(s1->K(t), s2->K(t))) << t;
    }
  }
}
