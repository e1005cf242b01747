#pragma once
// The controller the closed loop runs: the task's whole motion is solved offline first (the
// reference plan), then the receding-horizon controller starts from it and uses it
// to seed the nodes each shift brings into its window (RecedingHorizonController::setReference).
#include <memory>

#include "mpc/offline_plan.hpp"
#include "mpc/receding_horizon.hpp"

namespace mpc {

struct PlannedController {
  std::unique_ptr<RecedingHorizonController> controller;
  std::shared_ptr<const Plan> plan;
  double plan_wall_s = 0;  // offline solve time
};

/// Builds the task's models, solves the reference plan (options.threads threads; plan_coarsening
/// as in solveCoarseToFine) and the controller sharing both. Allocates; set-up time.
/// The default solves on the task's nodes alone: coarse-first, the table at 0.80 m ends in a
/// worse minimum, and the closed loop met fewer targets (docs/journal/sim.md, seventeenth session).
PlannedController makePlannedController(const Task& task, const RecedingHorizonOptions& options,
                                        int plan_coarsening = 1);

/// The controller for plan, solved beforehand for task (e.g. by chooseHandPoint); plan_wall_s
/// is then 0. Allocates; set-up time.
PlannedController makePlannedController(const Task& task, const RecedingHorizonOptions& options, Plan plan);

}  // namespace mpc
