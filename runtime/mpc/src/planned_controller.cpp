#include "mpc/planned_controller.hpp"

#include <chrono>

namespace mpc {

PlannedController makePlannedController(const Task& task, const RecedingHorizonOptions& options, int plan_coarsening) {
  const TaskModels models = buildTaskModels(task, {.torque_limits = options.box});
  const auto t0 = std::chrono::steady_clock::now();
  PlanOptions po;
  po.threads = options.threads;
  po.box = options.box;
  Plan plan = solveCoarseToFine(task, models, po, plan_coarsening);
  const double plan_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  PlannedController out = makePlannedController(task, options, std::move(plan));
  out.plan_wall_s = plan_wall_s;
  return out;
}

PlannedController makePlannedController(const Task& task, const RecedingHorizonOptions& options, Plan plan) {
  PlannedController out;
  out.plan = std::make_shared<const Plan>(std::move(plan));
  // The controller's costs track the plan (posture and control references) besides the task's.
  auto tracking = std::make_shared<const TaskModels>(
      buildTaskModels(task, {.torque_limits = options.box, .reference = {out.plan->xs, out.plan->us}}));
  out.controller = std::make_unique<RecedingHorizonController>(task, tracking, options);
  out.controller->setReference(out.plan);
  return out;
}

}  // namespace mpc
