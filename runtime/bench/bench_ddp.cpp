// bench_ddp: FDDP on TALOS through the generated kernels, per iteration, broken down into
// derivatives (calc + calcDiff over the pool, gaps), backward pass, forward pass and line search.
// Problem (runtime/tests/talos_problem.hpp): both feet in 6D contact, 100 nodes, dt = 10 ms,
// CoM tracking, right-hand SE(3) placement, posture and control regularisation, from half_sitting
// with the quasi-static torques as the warm start; one and two threads.
//
//   build/bin/bench_ddp --benchmark_repetitions=5 --benchmark_out=ddp.json --benchmark_out_format=json
//
// BM_TalosReach_FirstIteration: one benchmark iteration = setCandidate(warm start) + solve(1);
// the counters are the first FDDP iteration's phases (ms): ms_calc_diff, ms_backward,
// ms_line_search (all forward passes of the line search), ms_forward_pass (one of them),
// ms_iteration = ms_calc_diff + ms_backward + ms_line_search.
// BM_TalosReach_TenIterations: solve(10) from the warm start; counters are the mean phases
// per iteration (calcDiff and backward pass over the 11 evaluations, the closing one included;
// line search over the 10 iterations that ran one), ms_wall_per_iteration = the wall time of
// solve(10) / 10 (closing evaluation included), and the final cost / gap.
// BM_TalosReachRk4_TenIterations: the same on RK4 nodes (the integrator option: four dynamics
// evaluations per node, dense [Fx Fu]).
#include <benchmark/benchmark.h>

#include <chrono>

#include "runtime/fddp.hpp"
#include "talos_problem.hpp"

using namespace runtime;

namespace {

struct Setup {
  explicit Setup(Integrator integrator) : p(rt_talos::makeReachProblem(t, 100, 0.01, false, integrator)) {}
  rt_talos::Talos t;
  rt_talos::ReachProblem p;
  std::vector<VectorXd> us = std::vector<VectorXd>(100, p.u0);
};

Setup& setup(Integrator integrator = Integrator::SemiImplicitEuler) {
  static Setup euler(Integrator::SemiImplicitEuler);
  if (integrator == Integrator::SemiImplicitEuler) return euler;
  static Setup rk4(Integrator::RK4);
  return rk4;
}

// n_eval: derivative evaluations and backward passes; n_ls: line searches.
void counters(benchmark::State& state, double diff, double bwd, double fwd, double trials, double n_eval,
              double n_ls) {
  const double per_eval = 1e3 / std::max(1.0, n_eval), per_ls = 1e3 / std::max(1.0, n_ls);
  state.counters["ms_calc_diff"] = diff * per_eval;
  state.counters["ms_backward"] = bwd * per_eval;
  state.counters["ms_line_search"] = fwd * per_ls;
  state.counters["ms_forward_pass"] = trials > 0 ? fwd * 1e3 / trials : 0.0;
  state.counters["ms_iteration"] = (diff + bwd) * per_eval + fwd * per_ls;
  state.counters["line_search_trials"] = trials / std::max(1.0, n_ls);
  state.counters["threads"] = static_cast<double>(state.range(0));
}

void BM_TalosReach_FirstIteration(benchmark::State& state) {
  Setup& s = setup();
  SolverOptions o;
  o.threads = static_cast<int>(state.range(0));
  SolverFDDP solver(s.p.problem, o);
  double diff = 0, bwd = 0, fwd = 0, trials = 0, n = 0;
  for (auto _ : state) {
    solver.setCandidate({}, s.us);
    const SolveResult r = solver.solve(1);
    benchmark::DoNotOptimize(r.cost);
    const IterationStats& st = solver.stats(0);
    diff += st.t_calc_diff;
    bwd += st.t_backward;
    fwd += st.t_forward;
    trials += st.line_search_trials;
    n += 1;
  }
  counters(state, diff, bwd, fwd, trials, n, n);
}

void tenIterations(benchmark::State& state, Integrator integrator) {
  Setup& s = setup(integrator);
  SolverOptions o;
  o.threads = static_cast<int>(state.range(0));
  SolverFDDP solver(s.p.problem, o);
  double diff = 0, bwd = 0, fwd = 0, trials = 0, n_eval = 0, n_ls = 0, wall = 0, cost = 0, gap = 0;
  for (auto _ : state) {
    solver.setCandidate({}, s.us);
    const auto t0 = std::chrono::steady_clock::now();
    const SolveResult r = solver.solve(10);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (int i = 0; i < solver.statsCount(); ++i) {
      const IterationStats& st = solver.stats(i);
      diff += st.t_calc_diff;
      bwd += st.t_backward;
      fwd += st.t_forward;
      trials += st.line_search_trials;
      n_eval += 1;
    }
    n_ls += r.iterations;
    cost = r.cost;
    gap = r.gap;
  }
  counters(state, diff, bwd, fwd, trials, n_eval, n_ls);
  state.counters["ms_wall_per_iteration"] = wall * 1e3 / std::max(1.0, n_ls);
  state.counters["final_cost"] = cost;
  state.counters["final_gap"] = gap;
}

void BM_TalosReach_TenIterations(benchmark::State& state) { tenIterations(state, Integrator::SemiImplicitEuler); }
void BM_TalosReachRk4_TenIterations(benchmark::State& state) { tenIterations(state, Integrator::RK4); }

}  // namespace

BENCHMARK(BM_TalosReach_FirstIteration)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TalosReach_TenIterations)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TalosReachRk4_TenIterations)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
