#include "mpc/planned_controller.hpp"

#include <chrono>

namespace mpc {

PlannedController makePlannedController(const Task& task, const RecedingHorizonOptions& options, int plan_coarsening) {
  auto models = std::make_shared<const TaskModels>(buildTaskModels(task, {.torque_limits = options.box}));
  PlannedController out;
  const auto t0 = std::chrono::steady_clock::now();
  PlanOptions po;
  po.threads = options.threads;
  po.box = options.box;
  out.plan = std::make_shared<const Plan>(solveCoarseToFine(task, *models, po, plan_coarsening));
  out.plan_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The controller's costs track the plan (posture and control references) besides the task's.
  auto tracking = std::make_shared<const TaskModels>(
      buildTaskModels(task, {.torque_limits = options.box, .reference = {out.plan->xs, out.plan->us}}));
  out.controller = std::make_unique<RecedingHorizonController>(task, tracking, options);
  out.controller->setReference(out.plan);
  return out;
}

}  // namespace mpc
