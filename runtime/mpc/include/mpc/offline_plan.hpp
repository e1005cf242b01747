#pragma once
// The offline solve of a whole task over every timeline node at once, from the task's reference
// posture with quasi-static torques (no per-run or phase-by-phase warm start): FDDP with the torque
// limits as a soft barrier until converged, then (box) box-FDDP with the hard limits from there.
#include <vector>

#include "mpc/task_models.hpp"
#include "runtime/fddp.hpp"

namespace mpc {

struct PlanOptions {
  int threads = 2;
  int max_iter = 200;
  bool box = true;          // second stage: SolverBoxFDDP with the hard torque limits
  double th_stop = 1e-6;    // on sum_t ||Qu_t||^2
  // Raise the regularisation after a step of 1/16 or less (the solver's default is 1/100). From
  // the standing start the first steps are 1/16: at the floor regularisation (1e-9) the Newton
  // step overshoots: the paper task took 63 iterations, 49 with this.
  double th_stepinc = 0.1;
  // solveCoarseToFine's coarser levels stop here: they only make the next level's warm start.
  // At 1 the 40 ms level of the paper task stops after 65 iterations instead of 77, with the same
  // optimum on the task's nodes.
  double coarse_th_stop = 1.0;
};

struct CoarseLevel {  // one level of solveCoarseToFine
  double dt = 0;          // s, its node period
  int iterations = 0;
  double solve_time_s = 0;
};

struct Plan {
  runtime::SolveResult result;      // of the last stage; iterations summed over both, t_total over all
  int stage1_iterations = 0;        // FDDP iterations before the box stage
  std::vector<Eigen::VectorXd> xs;  // N + 1 states (nx)
  std::vector<Eigen::VectorXd> us;  // N controls (nu, empty on impact nodes)
  std::vector<runtime::IterationStats> stats;  // both stages, in order
  std::vector<CoarseLevel> coarse_levels;  // solveCoarseToFine: the solves on coarser nodes, coarsest first
};

/// The iterations of plan's solves on coarser nodes, summed over its levels.
int coarseIterations(const Plan& plan);

/// Solves the whole timeline of m. Allocates (set-up and results); not for the real-time path.
Plan solveOffline(const TaskModels& m, const PlanOptions& options);

/// The whole timeline of m (built from task) solved first on nodes coarsening dt apart (FDDP from
/// the standing start), then on nodes half as far apart while the coarsening halves evenly (4:
/// 40 ms, then 20 ms), each level from the previous one's solution resampled as
/// ReSolveOptions::coarsening does, and last on m's nodes (both stages). The coarser levels stop
/// at options.coarse_th_stop. The result's t_total includes theirs. coarsening 1: solveOffline.
/// Allocates.
Plan solveCoarseToFine(const Task& task, const TaskModels& m, const PlanOptions& options, int coarsening);

/// talos_plan's coarsening: 40 ms, 20 ms, then the task's nodes (2.1 to 2.4 times faster than
/// solveOffline to the same optimum on the paper task).
inline constexpr int kDefaultPlanCoarsening = 4;

/// plan re-solved from node i_from on with m's costs (e.g. visual targets learned since it was
/// made): box-FDDP (FDDP without options.box) from plan's state at i_from, warm-started from its
/// trajectory after it. warm_start_feasible: m's dynamics leave that trajectory feasible (plan
/// was solved on m's nodes); otherwise its gaps are closed. The nodes before i_from are plan's.
/// Allocates; not for the real-time path.
Plan resolveFrom(const TaskModels& m, const Plan& plan, int i_from, const PlanOptions& options,
                 bool warm_start_feasible = true);

struct ReSolveOptions {
  double visual_ramp_s = TaskModelOptions{}.visual_ramp_s;  // the visual weight's and targets' ramp from t_from
  // > 1: solved on nodes this many dt apart (fewer nodes: a faster re-solve; the phases must
  // last multiples of that period), then resampled onto the task's nodes: states interpolated
  // on the manifold, controls held over each coarse node (the plan's gap is then that on the
  // task's nodes). Three iterations on the task's nodes after resampling (tried) left a gap of
  // 0.23 of the 0.25.
  int coarsening = 1;
};

/// plan, made for other visual targets, re-solved from node i_from (at time t_from) on for task's,
/// as the receding horizon's ReferenceReplanner does: on task's models with the visual weight
/// ramping in over visual_ramp_s from t_from, the targets moving from plan's to task's
/// (targets_moved_by: task's minus plan's, m, world) and the hand's force held near plan's
/// meanwhile (TaskModelOptions::resolve_from_s), built on robot. Returns those models (on the
/// task's nodes) with the plan. Allocates; not for the real-time path.
struct ReSolve {
  TaskModels models;
  Plan plan;
};
ReSolve resolveForTargets(const Task& task, std::shared_ptr<const runtime::RobotBinding> robot, const Plan& plan,
                          const Eigen::Vector3d& targets_moved_by, int i_from, double t_from,
                          const PlanOptions& options, const ReSolveOptions& resolve = {});

}  // namespace mpc
