// talos_plan: solves a task file's whole motion offline (one box-FDDP over every node) and writes
// metrics.json, trajectory.csv, signals.csv and the PNG plots (tools/plot_plan.py) to --out.
// --target-shift moves the four target points; with --resolve-from the plan is first solved for
// the task's points and then re-solved from that time on for the moved ones, as the
// receding-horizon controller's ReferenceReplanner does (the written plan is the re-solve's).
// The solve runs on coarser nodes first (--coarsening, 40 ms and 20 ms by default) and ends on
// the task's nodes from there; --coarsening 1 solves on the task's nodes alone. --hand-offsets
// solves the whole plan on the task's nodes for each hand point given and writes the one of
// least cost (mpc::chooseHandPoint).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <utility>
#include <vector>

#include "mpc/hand_point_choice.hpp"
#include "mpc/offline_plan.hpp"
#include "mpc/plan_metrics.hpp"
#include "mpc/task.hpp"
#include "mpc/task_models.hpp"

namespace {

// The plan of task (its points moved): coarse-first on its nodes, or, with resolve_from_s >= 0,
// solved for the task as written and re-solved from that time on (models become the re-solve's).
mpc::Plan solvePlan(const mpc::Task& task_as_written, const mpc::Task& task, mpc::TaskModels& models,
                    const mpc::PlanOptions& opt, int coarsening, double resolve_from_s,
                    const mpc::ReSolveOptions& resolve) {
  if (resolve_from_s < 0) {
    mpc::Plan plan = mpc::solveCoarseToFine(task, models, opt, coarsening);
    for (const mpc::CoarseLevel& l : plan.coarse_levels)
      fmt::print("on {} s nodes: {} iterations in {:.2f} s\n", l.dt, l.iterations, l.solve_time_s);
    return plan;
  }
  const int i_from = models.timeline.indexAt(resolve_from_s);
  if (i_from >= models.timeline.size())
    throw std::invalid_argument(fmt::format("--resolve-from {} s: the task ends at {} s", resolve_from_s,
                                            models.timeline.duration()));
  const mpc::Plan first = mpc::solveOffline(mpc::buildTaskModels(task_as_written, {.torque_limits = opt.box}), opt);
  const double t_from = models.timeline.node(i_from).t;
  fmt::print("plan for the task's points: {} after {} iterations; re-solving from node {} ({} s)\n",
             runtime::toString(first.result.status), first.result.iterations, i_from, t_from);
  const Eigen::Vector3d moved_by = task.visual.points_W[0] - task_as_written.visual.points_W[0];
  mpc::ReSolve re = mpc::resolveForTargets(task, models.robot, first, moved_by, i_from, t_from, opt, resolve);
  models = std::move(re.models);
  return std::move(re.plan);
}

// The hand point of least plan cost among task's moved by offsets; task becomes the chosen one's,
// models its models.
mpc::Plan solveForBestHandPoint(mpc::Task& task, mpc::TaskModels& models, const std::vector<Eigen::Vector2d>& offsets,
                                const mpc::PlanOptions& opt) {
  mpc::HandPointChoice choice = mpc::chooseHandPoint(task, offsets, opt);
  fmt::print("{}", mpc::describeHandPointChoice(choice));
  task = std::move(choice.task);
  models = mpc::buildTaskModels(task, {.torque_limits = opt.box});
  return std::move(choice.plan);
}

void printSummary(const mpc::Plan& plan, const mpc::PlanMetrics& metrics) {
  fmt::print("{} after {} iterations in {:.2f} s: cost {:.6g}, gap {:.3g}; visual error max {:.2f} px, hand "
             "error {:.4f} m, CoM rms {:.4f} m, torque ratio {:.3f}, hand force peak {:.1f} N / final {:.1f} N\n",
             runtime::toString(plan.result.status), metrics.iterations, metrics.solve_time_s, metrics.cost_final,
             metrics.gap_final, metrics.visual_error_px_final_max, metrics.hand_position_error_m,
             metrics.com_tracking_error_rms_m, metrics.max_torque_ratio, metrics.hand_force_peak_n,
             metrics.hand_force_final_n);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Solve a TALOS task file offline and write metrics, trajectory and plots"};
  app.footer("Exit status: 0 converged, 2 not converged (the files are written), 1 error.");
  std::string task_file, out_dir = "results/plan";
  mpc::PlanOptions opt;
  bool no_box = false, no_plots = false;
  std::vector<double> target_shift{0, 0, 0};
  double resolve_from_s = -1;
  std::vector<double> hand_offsets;
  mpc::ReSolveOptions resolve;
  app.add_option("--task", task_file, "task file (models/talos/tasks/*.yaml)")->required()->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "output folder (created)")->capture_default_str();
  app.add_option("--threads", opt.threads, "threads of the derivative pool")->capture_default_str()->check(
      CLI::Range(1, 64));
  app.add_option("--max-iter", opt.max_iter, "FDDP iterations at most")->capture_default_str()->check(
      CLI::PositiveNumber);
  app.add_option("--th-stop", opt.th_stop, "convergence threshold on sum ||Qu||^2")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--th-stepinc", opt.th_stepinc, "raise the regularisation after a step this short or shorter")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--target-shift", target_shift, "move the four target points by DX DY DZ (m, world)")
      ->expected(3)
      ->capture_default_str();
  CLI::Option* resolve_from = app.add_option("--resolve-from", resolve_from_s,
                 "solve for the task's points, then re-solve from this time (s) on for the moved points")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--visual-ramp", resolve.visual_ramp_s,
                 "with --resolve-from: the visual weight rises over this time (s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber)
      ->needs(resolve_from);
  app.add_option("--resolve-coarsening", resolve.coarsening,
                 "with --resolve-from: re-solve on nodes this many dt apart, then resample onto the task's")
      ->capture_default_str()
      ->check(CLI::PositiveNumber)
      ->needs(resolve_from);
  int coarsening = mpc::kDefaultPlanCoarsening;
  CLI::Option* coarsening_option = app.add_option("--coarsening", coarsening,
                 "solve on nodes this many dt apart first, then on nodes half as far apart while that halves "
                 "evenly, then on the task's (1: on the task's nodes alone; for a new task compare the cost with 2: "
                 "4 ended in a worse minimum for a 0.80 m table)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber)
      ->excludes(resolve_from);
  app.add_option("--hand-offsets", hand_offsets,
                 "DX DY [DX DY ...]: solve the whole plan, on the task's nodes, with the hand's table point "
                 "moved by each (m, world; 0 0 for the task's) and keep the one of least cost")
      ->expected(2, 64)
      ->excludes(resolve_from)
      ->excludes(coarsening_option);
  app.add_flag("--no-box", no_box, "plain FDDP without the torque limits");
  app.add_flag("--no-plots", no_plots, "skip the PNG plots");
  CLI11_PARSE(app, argc, argv);
  opt.box = !no_box;

  try {
    const std::vector<Eigen::Vector2d> offsets = mpc::handOffsetsFromPairs(hand_offsets, "--hand-offsets");
    const mpc::Task task_as_written = mpc::loadTask(task_file);
    std::filesystem::create_directories(out_dir);  // before the solve: an unwritable folder fails now
    mpc::Task task =
        mpc::withTargetsShifted(task_as_written, Eigen::Vector3d(target_shift[0], target_shift[1], target_shift[2]));
    mpc::TaskModels models = mpc::buildTaskModels(task, {.torque_limits = opt.box});
    fmt::print("{}: {} nodes ({} s at dt {} s), {} phases; solving on {} thread(s)\n", task.file.string(),
               models.timeline.size(), task.duration(), task.dt, task.phases.size(), opt.threads);
    const mpc::Plan plan = offsets.empty()
                               ? solvePlan(task_as_written, task, models, opt, coarsening, resolve_from_s, resolve)
                               : solveForBestHandPoint(task, models, offsets, opt);
    const mpc::PlanMetrics metrics = mpc::evaluatePlan(task, models, plan);

    const std::filesystem::path out(out_dir);
    mpc::writeMetricsJson(out / "metrics.json", task, metrics, plan);
    mpc::writeTrajectoryCsv(out / "trajectory.csv", models, metrics, plan);
    mpc::writeSignalsCsv(out / "signals.csv", metrics);
    printSummary(plan, metrics);
    if (!no_plots) {
      const std::string cmd = fmt::format("'{}' '{}' '{}'", PLOT_PYTHON, MPC_PLOT_SCRIPT, out.string());
      if (std::system(cmd.c_str()) != 0) fmt::print(stderr, "warning: plotting failed ({})\n", cmd);
    }
    fmt::print("wrote {}\n", out.string());
    return metrics.converged ? 0 : 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "talos_plan: {}\n", e.what());
    return 1;
  }
}
