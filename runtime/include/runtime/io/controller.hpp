// The receding-horizon controller as the closed loop sees it: at each camera frame it gets the
// measured state and the newest features and writes a policy (see policy.hpp). The simulator,
// and later the robot's process, drive any Controller the same way; how long replan() takes is
// measured by the caller (in lock-step simulation it becomes latency in sim time).
#pragma once
#include <array>

#include "runtime/io/image_features.hpp"
#include "runtime/io/measured_state.hpp"
#include "runtime/io/policy.hpp"

namespace runtime::io {

enum class ReplanStatus { kOk, kNotConverged, kFailed };

// What the last replan's solver did: for the replan log and, later, telemetry.
struct ReplanReport {
  int iterations = 0;          // solver iterations (line searches) run
  double step = 0;             // step length the last line search accepted (0: none)
  int line_search_trials = 0;  // rollouts of the last line search
  double cost = 0;             // cost of the trajectory the policy comes from
  double gap = 0;              // max-norm of the shooting gaps before the last step (the warm
                               // start's mismatch with the measured state and the tail)
  std::array<double, 3> target_shift{};  // m, world: the estimated displacement of the visual
                                         // targets from the task's points (0 without targets)
  int reference_updates = 0;  // reference plans re-solved for moved targets and adopted since reset
  double reference_solve_s = 0;  // wall time of the last adopted re-solve (its own thread)
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const noexcept = 0;
  // A policy sized for this controller's horizon (set-up time: allocates).
  virtual Policy make_policy() const = 0;
  // Called once before the first replan with the initial measured state.
  virtual void reset(const MeasuredState& x0) = 0;
  // Fills out (sized for this controller's horizon: out.max_knots() >= the knots it writes) from
  // x and features. kNotConverged still yields a usable policy; kFailed leaves out unusable and
  // the loop keeps the previous one. Must not allocate after reset().
  virtual ReplanStatus replan(const MeasuredState& x, const ImageFeatures& features, Policy& out) = 0;
  // The last replan's solver statistics (zeros from a controller that solves nothing).
  virtual ReplanReport last_report() const = 0;
};

}  // namespace runtime::io
