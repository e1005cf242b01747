// bench_solver: per-iteration cost of FDDP / box-FDDP on an LQ problem of TALOS sizes
// (T = 100 nodes, ndx = 76, nu = 32), 1 and 2 threads, broken down into calcDiff, backward pass
// and forward pass / line search (counters, ms per iteration).
//
//   build/bin/bench_solver --benchmark_format=json --benchmark_repetitions=5
//
// One benchmark iteration = one solver iteration from the same feasible warm start:
// solve(1) runs calc + calcDiff, a backward pass, the line search, then the closing
// calcDiff + backward pass at the new iterate (the gains returned with the plan). The counters
// report the first iteration's phases; "ms_iteration" is their sum, the time of one FDDP
// iteration proper.
#include <benchmark/benchmark.h>

#include <random>

#include <Eigen/Dense>

#include "runtime/fddp.hpp"
#include "runtime/lq.hpp"
#include "test_problems.hpp"

using namespace runtime;

namespace {

using rt_test::randn;

// LQ dynamics and costs, but calcDiff also does a dense product of the size of Fxu per node
// (~25 us), standing in for the generated derivative kernels: shows how the pool scales when
// derivatives cost compute rather than copies.
class ActionModelHeavyLQ final : public ActionModel {
 public:
  ActionModelHeavyLQ(std::shared_ptr<const ActionModelLQ> lq, const MatrixXd& M1, const MatrixXd& M2)
      : ActionModel(lq->statePtr(), lq->nu()), lq_(std::move(lq)), M1_(M1), M2_(M2) {}
  void calc(ActionData& d, ConstVecRef x, ConstVecRef u) const override { lq_->calc(d, x, u); }
  void calcDiff(ActionData& d, ConstVecRef x, ConstVecRef u) const override {
    auto F = d.Fxu();
    F.noalias() = M1_ * M2_;  // discarded: overwritten by the LQ derivatives below
    benchmark::DoNotOptimize(F.data());
    lq_->calcDiff(d, x, u);
  }

 private:
  std::shared_ptr<const ActionModelLQ> lq_;
  MatrixXd M1_, M2_;
};

std::shared_ptr<ShootingProblem> makeProblem(int n, int m, int T, bool limits, bool heavy = false) {
  std::mt19937 g(42);
  MatrixXd A0 = randn(g, n, n);
  MatrixXd A = MatrixXd::Identity(n, n) + 0.01 * A0;  // near identity, like a 10 ms Euler step
  MatrixXd B = 0.01 * randn(g, n, m);
  VectorXd c = 0.01 * randn(g, n, 1);
  MatrixXd W = randn(g, n + m, n + m) / std::sqrt(double(n + m));
  MatrixXd H = W * W.transpose() + MatrixXd::Identity(n + m, n + m);
  auto running = std::make_shared<ActionModelLQ>(A, B, c, H.topLeftCorner(n, n), H.bottomRightCorner(m, m),
                                                 H.topRightCorner(n, m), randn(g, n, 1), randn(g, m, 1));
  if (limits) running->setControlLimits(VectorXd::Constant(m, -0.5), VectorXd::Constant(m, 0.5));
  auto terminal = std::make_shared<ActionModelLQ>(10.0 * MatrixXd::Identity(n, n), randn(g, n, 1));
  std::vector<std::shared_ptr<const ActionModel>> nodes(T, running);
  if (heavy) {
    auto h = std::make_shared<ActionModelHeavyLQ>(running, randn(g, n, n), randn(g, n, n + m));
    if (limits) h->setControlLimits(VectorXd::Constant(m, -0.5), VectorXd::Constant(m, 0.5));
    nodes.assign(T, h);
  }
  return std::make_shared<ShootingProblem>(randn(g, n, 1), nodes, terminal);
}

void runSolver(benchmark::State& state, bool box, bool heavy = false, int structured = -1) {
  const int threads = static_cast<int>(state.range(0));
  const int T = 100, n = 76, m = 32;
  std::shared_ptr<ShootingProblem> problem;
  if (structured >= 0) {
    // TALOS's sizes with a free-flyer's 6 x 6 integrator blocks, near a 10 ms Euler step of
    // stable dynamics; `structured` selects the solver path.
    const rt_test::StructuredAffineScales near_identity{.coupling = 0.01, .blocks = 0.01, .dt = 0.01, .drift = 0.0,
                                                          .cost_floor = 1.0};
    auto model = std::make_shared<rt_test::StructuredAffine>(n / 2, m, 6, structured == 1, 42, near_identity);
    model->poison_ = false;  // the tests' NaN fill of the dense F is not the solver's cost
    std::mt19937 g(43);
    auto terminal = std::make_shared<ActionModelLQ>(10.0 * MatrixXd::Identity(n, n), randn(g, n, 1));
    problem = std::make_shared<ShootingProblem>(randn(g, n, 1),
                                                std::vector<std::shared_ptr<const ActionModel>>(T, model), terminal);
  } else {
    problem = makeProblem(n, m, T, box, heavy);
  }
  SolverOptions o;
  o.threads = threads;
  std::unique_ptr<SolverFDDP> s = box ? std::make_unique<SolverBoxFDDP>(problem, o)
                                      : std::make_unique<SolverFDDP>(problem, o);
  double t_diff = 0, t_bwd = 0, t_fwd = 0, trials = 0;
  long n_iter = 0;
  for (auto _ : state) {
    s->setCandidate({}, {});
    s->rollout();
    const SolveResult r = s->solve(1);
    benchmark::DoNotOptimize(r.cost);
    const IterationStats& st = s->stats(0);
    t_diff += st.t_calc_diff;
    t_bwd += st.t_backward;
    t_fwd += st.t_forward;
    trials += st.line_search_trials;
    ++n_iter;
  }
  const double k = 1e3 / static_cast<double>(std::max(1L, n_iter));
  state.counters["ms_calc_diff"] = t_diff * k;
  state.counters["ms_backward"] = t_bwd * k;
  state.counters["ms_forward"] = t_fwd * k;
  state.counters["ms_iteration"] = (t_diff + t_bwd + t_fwd) * k;
  state.counters["line_search_trials"] = trials / static_cast<double>(std::max(1L, n_iter));
  state.counters["threads"] = threads;
}

void BM_FDDP_LQ_T100_ndx76_nu32(benchmark::State& state) { runSolver(state, false); }
void BM_BoxFDDP_LQ_T100_ndx76_nu32(benchmark::State& state) { runSolver(state, true); }
void BM_FDDP_HeavyDerivatives_T100_ndx76_nu32(benchmark::State& state) { runSolver(state, false, true); }
void BM_FDDP_EulerDense_T100_ndx76_nu32(benchmark::State& state) { runSolver(state, false, false, 0); }
void BM_FDDP_EulerStructured_T100_ndx76_nu32(benchmark::State& state) { runSolver(state, false, false, 1); }

}  // namespace

BENCHMARK(BM_FDDP_LQ_T100_ndx76_nu32)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BoxFDDP_LQ_T100_ndx76_nu32)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FDDP_HeavyDerivatives_T100_ndx76_nu32)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FDDP_EulerDense_T100_ndx76_nu32)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FDDP_EulerStructured_T100_ndx76_nu32)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
