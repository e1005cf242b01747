#include "mpc/reference_replanner.hpp"

#include <chrono>
#include <exception>

namespace mpc {

ReferenceReplanner::ReferenceReplanner(const Task& task, const Timeline& timeline,
                                       std::shared_ptr<const runtime::RobotBinding> robot, const PlanOptions& options,
                                       const ReSolveOptions& resolve)
    : task_(task), timeline_(timeline), robot_(std::move(robot)), plan_options_(options), resolve_options_(resolve) {
  worker_ = std::thread([this] { work(); });
}

ReferenceReplanner::~ReferenceReplanner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

bool ReferenceReplanner::request(std::shared_ptr<const Plan> plan, const Eigen::Vector3d& plan_shift, int i_from,
                                 const Eigen::Vector3d& shift) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (busy_) return false;
    busy_ = pending_ = true;
    done_ = false;
    from_ = std::move(plan);
    i_from_ = i_from;
    shift_ = shift;
    plan_shift_ = plan_shift;
  }
  cv_.notify_all();
  return true;
}

bool ReferenceReplanner::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return busy_;
}

bool ReferenceReplanner::ready() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

ReferenceUpdate ReferenceReplanner::take() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return done_ || !busy_; });
  ReferenceUpdate out = std::move(result_);
  result_ = {};
  done_ = busy_ = false;
  return out;
}

void ReferenceReplanner::work() {
  for (;;) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return pending_ || stop_; });
    if (stop_) return;
    pending_ = false;
    const std::shared_ptr<const Plan> from = std::move(from_);
    const int i_from = i_from_;
    const Eigen::Vector3d shift = shift_, moved_by = shift_ - plan_shift_;
    lock.unlock();
    const Task moved = withTargetsShifted(task_, shift);

    const auto t0 = std::chrono::steady_clock::now();
    ReferenceUpdate r;
    r.shift = shift;
    r.from = i_from;
    try {
      // The visual weight and the targets ramp in from the re-solve's start, in the tracking
      // models too: the window then servoes the new targets as gradually as the reference it
      // tracks. Without the ramp and the force hold, a re-solve from 5.78 s (targets 10 cm
      // nearer) pressed the hand from 46 to 200 N at its first node, and the robot lifted off
      // the table tracking it.
      const double t_from = timeline_.node(i_from).t;
      r.plan = std::make_shared<const Plan>(
          resolveForTargets(moved, robot_, *from, moved_by, i_from, t_from, plan_options_, resolve_options_).plan);
      if (r.plan->result.status == runtime::SolverStatus::NumericalFailure)
        r.plan.reset();  // diverged: the controller keeps its reference
      else
        r.tracking = std::make_shared<const TaskModels>(
            buildTaskModels(moved, {.torque_limits = plan_options_.box,
                                     .reference = {r.plan->xs, r.plan->us},
                                     .robot = robot_,
                                     .resolve_from_s = t_from,
                                     .visual_ramp_s = resolve_options_.visual_ramp_s,
                                     .targets_moved_by = moved_by}));
    } catch (const std::exception&) {  // out of memory: the same
      r.plan.reset();
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    lock.lock();
    result_ = std::move(r);
    done_ = true;
    lock.unlock();
    cv_.notify_all();
  }
}

}  // namespace mpc
