#include "mpc/hand_point_choice.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <utility>

#include "mpc/plan_metrics.hpp"
#include "mpc/task_models.hpp"

namespace mpc {

Task withHandPointMoved(const Task& task, const Eigen::Vector2d& offset) {
  Task moved = task;
  moved.hand_contact_W.head<2>() += offset;
  if (!task.table.covers(moved.hand_contact_W.head<2>()))
    throw std::invalid_argument(fmt::format(
        "{}: hand_contact.point moved by ({:.3f}, {:.3f}) m to ({:.3f}, {:.3f}) is off the table (centre ({:.3f}, {:.3f}), size {:.3f} x {:.3f} m)",
        task.file.string(), offset.x(), offset.y(), moved.hand_contact_W.x(), moved.hand_contact_W.y(),
        task.table.center.x(), task.table.center.y(), task.table.size.x(), task.table.size.y()));
  return moved;
}

HandPointChoice chooseHandPoint(const Task& task, const std::vector<Eigen::Vector2d>& offsets,
                                const PlanOptions& options) {
  if (offsets.empty()) throw std::invalid_argument("chooseHandPoint: no candidate hand points");
  std::vector<Task> tasks;
  for (const Eigen::Vector2d& o : offsets) tasks.push_back(withHandPointMoved(task, o));  // all checked first

  HandPointChoice choice;
  auto better = [](const HandPointCandidate& a, const HandPointCandidate& b) {
    return a.converged != b.converged ? a.converged : a.cost < b.cost;
  };
  for (size_t i = 0; i < tasks.size(); ++i) {
    const TaskModels models = buildTaskModels(tasks[i], {.torque_limits = options.box});
    Plan plan = solveOffline(models, options);
    const PlanMetrics metrics = evaluatePlan(tasks[i], models, plan);
    const HandPointCandidate c{offsets[i], metrics.cost_final, metrics.converged, metrics.visual_error_px_final_max};
    choice.candidates.push_back(c);
    if (choice.best < 0 || better(c, choice.candidates[size_t(choice.best)])) {
      choice.best = static_cast<int>(i);
      choice.plan = std::move(plan);
    }
  }
  choice.task = std::move(tasks[size_t(choice.best)]);
  return choice;
}

std::vector<Eigen::Vector2d> handOffsetsFromPairs(const std::vector<double>& values, const std::string& option) {
  if (values.size() % 2 != 0)
    throw std::invalid_argument(fmt::format("{}: {} values, expected DX DY pairs", option, values.size()));
  std::vector<Eigen::Vector2d> offsets;
  for (size_t i = 0; i < values.size(); i += 2) offsets.emplace_back(values[i], values[i + 1]);
  return offsets;
}

std::string describeHandPointChoice(const HandPointChoice& choice) {
  std::string text;
  for (size_t i = 0; i < choice.candidates.size(); ++i) {
    const HandPointCandidate& c = choice.candidates[i];
    text += fmt::format("  hand point {:+.3f} {:+.3f} m: cost {:.3f}, {}, {:.2f} px{}\n", c.offset.x(), c.offset.y(),
                        c.cost, c.converged ? "converged" : "not converged", c.visual_error_px,
                        int(i) == choice.best ? "  <- kept" : "");
  }
  return text;
}

}  // namespace mpc
