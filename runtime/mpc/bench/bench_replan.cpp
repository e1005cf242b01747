// Replan latency of the receding-horizon controller on the paper's task: 1 s window (102
// nodes), box-FDDP, one DDP iteration per replan, one or two threads, six or ten line-search
// step lengths. The controller is warm started from the offline plan; each replan moves 3 nodes
// on (30 ms camera period) and measures a perturbed plan state, sweeping the whole 9 s motion
// (phases, impacts, the visual phase).
// Counters: median, p99 and max latency (ms) over the sweep's replans, and the replan rate the
// median allows (Hz).
// BM_ReferenceReSolve: the ReferenceReplanner's background re-solve of the visual phase for
// targets 10 cm nearer, from 5.2 s on (resolveForTargets), on the task's 10 ms nodes or on
// coarser ones; one thread, as the controller runs it. Counters: the solver's time (s) and per
// iteration (ms), the wall time with the models' build, the final image error (px) and the
// largest gap on the task's nodes.
// BM_OfflinePlan: the whole task's offline solve from the standing start (talos_plan), on the
// task's nodes alone or on coarser ones first (solveCoarseToFine), two threads. Counters: the
// solve time (s, the coarser levels' included), the iterations on the task's nodes and on the
// coarser ones, the final cost and image error (px).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "mpc/offline_plan.hpp"
#include "mpc/plan_metrics.hpp"
#include "mpc/receding_horizon.hpp"

namespace {

struct Shared {
  mpc::Task task;
  std::shared_ptr<const mpc::TaskModels> models;
  std::shared_ptr<const mpc::Plan> plan;
};

const Shared& shared() {
  static const Shared s = [] {
    Shared s;
    s.task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
    s.models = std::make_shared<const mpc::TaskModels>(mpc::buildTaskModels(s.task));
    s.plan = std::make_shared<const mpc::Plan>(mpc::solveOffline(*s.models, {}));
    return s;
  }();
  return s;
}

void BM_Replan(benchmark::State& state) {
  const Shared& s = shared();
  const auto& m = *s.models;
  mpc::RecedingHorizonOptions o;
  o.horizon_s = 1.0;
  o.threads = static_cast<int>(state.range(0));
  o.max_iter = static_cast<int>(state.range(1));
  o.line_search_steps = static_cast<int>(state.range(2));
  mpc::RecedingHorizonController ctrl(s.task, s.models, o);
  ctrl.setReference(s.plan);
  const int N = m.timeline.size();
  std::mt19937 gen(11);
  std::normal_distribution<double> n01;
  std::vector<double> lat;
  lat.reserve(1 << 16);
  double slowest_ms = 0, slowest_at_s = 0, slowest_trials = 0;
  double diff = 0, bwd = 0, fwd = 0, attempts = 0, trials = 0, n_iter = 0, failed = 0, no_step = 0;
  runtime::io::Policy policy = ctrl.make_policy();
  Eigen::VectorXd dx(m.state->ndx()), x(m.state->nx());
  runtime::io::ImageFeatures f;
  for (auto _ : state) {
    state.PauseTiming();
    ctrl.warmStart(0.0, *s.plan);
    state.ResumeTiming();
    for (int i = 0; i < N - 3; i += 3) {
      state.PauseTiming();
      for (int k = 0; k < dx.size(); ++k) dx[k] = 0.002 * n01(gen);
      m.state->integrate(s.plan->xs[i], dx, x);
      const auto px = mpc::projectTargets(s.task, m, x.head(m.robot->nq));
      f.stamp = m.timeline.node(i).t;
      f.n_points = 4;
      for (int p = 0; p < 4; ++p) {
        f.points[p].u = px[p].x();
        f.points[p].v = px[p].y();
        f.points[p].seen = std::isfinite(px[p].x());
      }
      state.ResumeTiming();
      const mpc::ReplanResult r = ctrl.replan(m.timeline.node(i).t, x, f);
      ctrl.writePolicy(policy);
      lat.push_back(r.wall_s * 1e3);
      if (lat.back() > slowest_ms)
        slowest_ms = lat.back(), slowest_at_s = m.timeline.node(i).t,
        slowest_trials = ctrl.solver().statsCount() ? ctrl.solver().stats(0).line_search_trials : 0;
      no_step += r.step == 0;
      failed += r.status == runtime::SolverStatus::RegularizationLimit || r.status == runtime::SolverStatus::NumericalFailure;
      for (int k = 0; k < ctrl.solver().statsCount(); ++k) {
        const runtime::IterationStats& st = ctrl.solver().stats(k);
        diff += st.t_calc_diff, bwd += st.t_backward, fwd += st.t_forward;
        attempts += st.backward_attempts, trials += st.line_search_trials, n_iter += 1;
      }
    }
  }
  std::sort(lat.begin(), lat.end());
  const double med = lat[lat.size() / 2];
  state.counters["median_ms"] = med;
  state.counters["p99_ms"] = lat[std::min(lat.size() - 1, static_cast<std::size_t>(0.99 * lat.size()))];
  state.counters["max_ms"] = lat.back();
  state.counters["max_at_s"] = slowest_at_s;  // timeline time of the slowest replan, and its step lengths tried
  state.counters["max_trials"] = slowest_trials;
  state.counters["replans"] = static_cast<double>(lat.size());
  state.counters["failed_replans"] = failed;  // the controller re-seeds the window from the reference after these
  state.counters["replans_without_step"] = no_step;  // the line search accepted no step length
  state.counters["rate_hz_at_median"] = 1e3 / med;
  // Mean per DDP iteration: phases (ms), backward attempts (regularisation retries), line-search trials.
  const double k = 1.0 / std::max(1.0, n_iter);
  state.counters["iter_ms_calc_diff"] = 1e3 * diff * k;
  state.counters["iter_ms_backward"] = 1e3 * bwd * k;
  state.counters["iter_ms_forward"] = 1e3 * fwd * k;
  state.counters["iter_backward_attempts"] = attempts * k;
  state.counters["iter_line_search_trials"] = trials * k;
}

void BM_ReferenceReSolve(benchmark::State& state) {
  const Shared& s = shared();
  const auto& m = *s.models;
  const Eigen::Vector3d shift(-0.10, 0, 0);
  const mpc::Task moved = mpc::withTargetsShifted(s.task, shift);
  const int i_from = m.timeline.indexAt(5.2);
  const mpc::PlanOptions options{.threads = 1, .max_iter = static_cast<int>(state.range(1))};
  const mpc::ReSolveOptions resolve{.coarsening = static_cast<int>(state.range(0))};
  mpc::Plan plan;
  for (auto _ : state)
    plan = mpc::resolveForTargets(moved, m.robot, *s.plan, shift, i_from, m.timeline.node(i_from).t, options, resolve).plan;
  state.counters["solve_s"] = plan.result.t_total;
  state.counters["iter_ms"] = 1e3 * plan.result.t_total / std::max(1, plan.result.iterations);
  state.counters["iterations"] = plan.result.iterations;
  state.counters["px_final"] = mpc::evaluatePlan(moved, m, plan).visual_error_px_final_max;
  state.counters["gap"] = plan.result.gap;
}

void BM_OfflinePlan(benchmark::State& state) {
  const Shared& s = shared();
  const int coarsening = static_cast<int>(state.range(0));
  mpc::Plan plan;
  for (auto _ : state)
    plan = mpc::solveCoarseToFine(s.task, *s.models, {}, coarsening);
  state.counters["solve_s"] = plan.result.t_total;
  state.counters["iterations"] = plan.result.iterations;
  state.counters["iterations_on_coarse_nodes"] = mpc::coarseIterations(plan);
  state.counters["cost"] = plan.result.cost;
  state.counters["converged"] = plan.result.status == runtime::SolverStatus::Converged;
  state.counters["px_final"] = mpc::evaluatePlan(s.task, *s.models, plan).visual_error_px_final_max;
}

}  // namespace

// args: threads, DDP iterations per replan, line-search step lengths (the default ten, and six
// for the comparison in one run)
BENCHMARK(BM_Replan)
    ->ArgNames({"threads", "iters", "steps"})
    ->Args({2, 1, 10})
    ->Args({2, 1, 6})
    ->Args({1, 1, 10})
    ->Args({2, 2, 10})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
// args: coarsening (1: the task's nodes), iterations at most
BENCHMARK(BM_ReferenceReSolve)
    ->ArgNames({"coarsening", "iters"})
    ->Args({1, 10})
    ->Args({4, 10})
    ->Args({4, 50})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
// args: coarsening (1: the task's nodes alone; 4: 40 ms, 20 ms, then the task's nodes)
BENCHMARK(BM_OfflinePlan)->ArgNames({"coarsening"})->Arg(1)->Arg(4)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_MAIN();
