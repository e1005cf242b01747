#pragma once
// Re-solves the reference plan's visual phase for the targets the controller has learned, on a
// thread of its own. The receding horizon alone, one iteration per replan on a 1 s window, does
// not find the motion towards targets 10 cm from the plan's: with the plan kept, the x-shifted
// variants fell or ended 5 to 7 px off. The reach and the touch-down do not depend on the targets,
// so the plan is re-solved from a node after the hand's impact on (resolveFrom), warm-started
// from the current plan, and the tracking models are rebuilt on it. Its first second is anchored
// to the plan it replaces (TaskModelOptions::resolve_from_s): the visual weight ramps in, the
// targets move from the old plan's to the learned ones, and the hand's force is held near the old
// plan's meanwhile. The worker thread is created once;
// request() and take() do no heap allocation on the caller's thread (the solve allocates on the
// worker's).
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "mpc/offline_plan.hpp"
#include "mpc/task.hpp"
#include "mpc/task_models.hpp"

namespace mpc {

/// A re-solved reference and the models that track it, built on the controller's robot binding.
struct ReferenceUpdate {
  std::shared_ptr<const Plan> plan;
  std::shared_ptr<const TaskModels> tracking;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  // of the task's targets, that it was solved for
  double wall_s = 0;                     // of the solve and the models' build
  int from = 0;                          // the timeline node the re-solve starts at
};

class ReferenceReplanner {
 public:
  /// timeline: the task's (of the plans requested); options, resolve: of the background solve.
  ReferenceReplanner(const Task& task, const Timeline& timeline, std::shared_ptr<const runtime::RobotBinding> robot,
                     const PlanOptions& options, const ReSolveOptions& resolve);
  ~ReferenceReplanner();  // waits for a solve in progress
  ReferenceReplanner(const ReferenceReplanner&) = delete;
  ReferenceReplanner& operator=(const ReferenceReplanner&) = delete;

  /// Starts re-solving plan, made for the task's targets shifted by plan_shift, from node i_from
  /// on for them shifted by shift (m, world): i_from is where the result will be adopted, where
  /// the robot still tracks plan. False if busy.
  bool request(std::shared_ptr<const Plan> plan, const Eigen::Vector3d& plan_shift, int i_from,
               const Eigen::Vector3d& shift);
  bool busy() const;   // a request not yet taken
  bool ready() const;  // its result is there
  /// Waits for the requested solve and hands its result over (null plan: it diverged).
  ReferenceUpdate take();

 private:
  void work();

  const Task task_;
  const Timeline timeline_;
  std::shared_ptr<const runtime::RobotBinding> robot_;
  const PlanOptions plan_options_;
  const ReSolveOptions resolve_options_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false, done_ = false, stop_ = false, busy_ = false;
  std::shared_ptr<const Plan> from_;  // the request: plan, node, targets' shift
  int i_from_ = 0;
  Eigen::Vector3d shift_ = Eigen::Vector3d::Zero(), plan_shift_ = Eigen::Vector3d::Zero();
  ReferenceUpdate result_;
  std::thread worker_;  // last: started once the rest is constructed
};

}  // namespace mpc
