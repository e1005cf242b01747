#pragma once
// The controller the closed loop runs: the task's whole motion is solved offline first (the
// reference plan, solveOffline), then the receding-horizon controller starts from it and uses it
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

/// Builds the task's models, solves the reference plan (options.threads threads) and the
/// controller sharing both. Allocates; set-up time.
PlannedController makePlannedController(const Task& task, const RecedingHorizonOptions& options);

}  // namespace mpc
