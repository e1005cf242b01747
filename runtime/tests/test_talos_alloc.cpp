// Zero heap allocations in solve() on the TALOS contact problem after warm-up: 100 nodes of the
// double-support reach problem, one node re-bound every replan between its contact model, a
// single-support model and an impulse node (nu = 0), receding-horizon shifts and new x0; FDDP
// with 1 and 2 threads, box-FDDP (torque limits) with 2 threads, and FDDP on RK4 nodes (dense
// derivatives, the stages' scratch on the stack) with 2 threads. Built over the malloc-guarded
// core (runtime_talos_nomalloc) with the counting hook of tests/support.
#include <gtest/gtest.h>

#include "no_malloc_scope.hpp"
#include "runtime/fddp.hpp"
#include "talos_problem.hpp"

using namespace runtime;

namespace {

long talosReplans(int threads, bool box, int replans, Integrator integrator = Integrator::SemiImplicitEuler) {
  const rt_talos::Talos t;
  auto p = rt_talos::makeReachProblem(t, 100, 0.01, box, integrator);
  const std::shared_ptr<const ActionModel> nominal = p.running;
  const std::shared_ptr<const ActionModel> single = std::make_shared<ContactActionModel>(
      t.state, t.robot, "right_foot_6d", rt_talos::reachCosts(t, false), 0.01, Eigen::Vector2d(0, 50),
      t.contactRef("right_foot_6d", t.q0), integrator);
  const std::shared_ptr<const ActionModel> impulse =
      std::make_shared<ImpulseActionModel>(t.state, t.robot, "feet_2x6d", rt_talos::reachCosts(t, true));
  SolverOptions o;
  o.threads = threads;
  std::unique_ptr<SolverFDDP> s = box ? std::make_unique<SolverBoxFDDP>(p.problem, o)
                                      : std::make_unique<SolverFDDP>(p.problem, o);
  s->setCandidate({}, std::vector<VectorXd>(100, p.u0));
  std::mt19937 g(2);
  std::vector<VectorXd> x0s(8);
  for (auto& x : x0s) x = t.randomState(g, 0.01, 0.05);
  int bad = 0;
  auto replan = [&](int i) {
    p.problem->setX0(x0s[i % 8]);
    const ProblemStatus ps = p.problem->setNode(60, i % 3 == 0 ? nominal : (i % 3 == 1 ? single : impulse));
    if (ps != ProblemStatus::Ok) ++bad;
    s->shift(1);
    const SolveResult r = s->solve(2);
    if (r.status == SolverStatus::NumericalFailure || r.status == SolverStatus::InvalidArgument) ++bad;
  };
  for (int i = 0; i < 4; ++i) replan(i);  // warm-up (each node model bound once)
  long allocs = 0;
  {
    test_support::NoMallocScope c;
    for (int i = 0; i < replans; ++i) replan(i);
    allocs = c.count();
  }
  EXPECT_EQ(bad, 0);
  return allocs;
}

}  // namespace

TEST(TalosAlloc, FDDPOneThread) {
  const long a = talosReplans(1, false, 12);
  std::printf("[ alloc ] TALOS reach, FDDP, 1 thread, 12 replans x 2 iterations: %ld allocations\n", a);
  EXPECT_EQ(a, 0);
}

TEST(TalosAlloc, FDDPTwoThreads) {
  const long a = talosReplans(2, false, 12);
  std::printf("[ alloc ] TALOS reach, FDDP, 2 threads, 12 replans x 2 iterations: %ld allocations\n", a);
  EXPECT_EQ(a, 0);
}

TEST(TalosAlloc, BoxFDDPTwoThreads) {
  const long a = talosReplans(2, true, 12);
  std::printf("[ alloc ] TALOS reach, box-FDDP, 2 threads, 12 replans x 2 iterations: %ld allocations\n", a);
  EXPECT_EQ(a, 0);
}

TEST(TalosAlloc, FDDPTwoThreadsRk4) {
  const long a = talosReplans(2, false, 12, Integrator::RK4);
  std::printf("[ alloc ] TALOS reach, FDDP on RK4 nodes, 2 threads, 12 replans x 2 iterations: %ld allocations\n", a);
  EXPECT_EQ(a, 0);
}
