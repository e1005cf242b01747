#pragma once
// The receding-horizon controller of a task: a box-FDDP over a window of the task's timeline
// (1 s by default) that, at each replan,
//   1. shifts the previous solution to the new time (warm start; solver.shift by the nodes elapsed;
//      the new tail nodes come from the reference plan if one is set, see setReference),
//   2. re-binds every window node to the task model of the timeline node active at its time
//      (contact phase, impact, references; past the end the last node is held),
//   3. updates the world positions of the four target points from the measured image features:
//      the shift of the task's rigid pattern that fits them (fitTargetShift, from the camera pose
//      at the frame's exposure), low-pass filtered,
//   4. runs DDP iterations until converged, max_iter or the deadline, and
//   5. hands out the policy over the window: nominal states, torques and Riccati gains.
// The workspace (problem, solver, data of every node) is sized once for the longest window and
// the largest contact set; replan() does no heap allocation (runtime/mpc/tests/test_replan_alloc).
#include <chrono>
#include <memory>

#include "mpc/camera_pose_history.hpp"
#include "mpc/offline_plan.hpp"
#include "mpc/reference_replanner.hpp"
#include "mpc/target_shift_fit.hpp"
#include "mpc/task.hpp"
#include "mpc/task_models.hpp"
#include "runtime/fddp.hpp"
#include "runtime/io/controller.hpp"

namespace mpc {

struct RecedingHorizonOptions {
  double horizon_s = 1.0;       // window length (nodes: horizon_s / dt, plus impacts inside)
  int threads = 2;
  int max_iter = 1;             // DDP iterations per replan
  double deadline_s = 0.0;      // wall-clock budget of a replan's iterations (0: none)
  int reset_iter = 100;         // iterations of the first solve (reset), from quasi-static torques
  bool box = true;              // box-FDDP with the torque limits
  double target_gain = 0.5;     // low-pass gain of the target-point update (0: points fixed)
  double th_stop = 1e-6;
  // Step lengths a replan's line search tries: 1, 1/2, ..., 2^-(n-1) (a cold start always tries
  // ten, the solver's default). Six lowered bench_replan's p99 in three of four paired runs
  // (24.0 against 26.6 ms, medians of the four) and won 17 of 27 fixed-latency variant runs
  // against 14, but the paper run's touch-down then peaked at 489 N instead of 150 N
  // (docs/journal/sim.md, ninth session).
  int line_search_steps = 10;
  // false: the last iteration ends with its line search, the policy's gains are those of the
  // iterate before it (SolverOptions::final_backward): one evaluation and backward pass less.
  bool final_backward = false;
  // The hand's touch-down: when the measured contact point is within touch_tolerance_m of the
  // table top during the last touch_window_s before the planned impact, the rest of the
  // timeline moves earlier to start at the measured touch (a controller still planning a free
  // hand would push it into the table until the planned time). 0: planned time only. The
  // tolerance is the contact itself: at 3 mm the three-contact window held the hand above the
  // table and its policy then drove it down onto it (docs/journal/sim.md, eighth session).
  double touch_window_s = 0.3;
  double touch_tolerance_m = 0.0005;
  // Multiplier of the Riccati gains in the policy. They assume the model's rigid contacts and the
  // measured state at the window's start; the policy reaches the joints a compute time later, on
  // soft soles. On TALOS the full gains roll the unloading foot before the step (its sole's
  // centre rose 8 mm at 0.9, 1.6 mm at 0.75, 0.6 mm at 0.6; docs/journal/sim.md).
  double feedback_gain = 0.7;
  // The policy reaches the joints a compute time after its state was measured. true: the
  // controller's replan (the io::Controller one) first carries the measured state forward by
  // the previous replan's compute time, or compensated_delay_s (at the measured velocity and
  // the reference plan's acceleration), and plans from there.
  bool latency_compensation = false;
  double compensated_delay_s = -1;  // >= 0: the compensated delay, fixed (a known output latency)
  // With a reference plan: once the targets' estimate has settled (two frames' fits within 2 mm)
  // this far (m) from the targets the reference was solved for, its visual phase is re-solved
  // for the estimate in the background (ReferenceReplanner; 0: never). The controller adopts the
  // result when it is ready (reference_replan_delay_s < 0), or at its first replan at least
  // reference_replan_delay_s after the request, waiting for it if need be (a lock-step
  // simulation that repeats to the bit); the re-solve starts at that node (after the hand's
  // impact), where the robot still tracks the old reference.
  // It runs on nodes reference_replan_coarsening dt apart (ReSolveOptions::coarsening): 50
  // iterations on 40 ms nodes took 4.1 s on a host 3.8 times slower than the ninth session's,
  // about the 1 s its adoption assumes in the simulator's lock-step suites there (bench_replan
  // BM_ReferenceReSolve; docs/mpc.md, "Re-solving the reference for moved targets").
  double reference_replan_shift_m = 0.02;
  double reference_replan_delay_s = -1;
  int reference_replan_iterations = 50;
  int reference_replan_coarsening = 4;
};

struct ReplanResult {
  runtime::SolverStatus status = runtime::SolverStatus::MaxIterations;
  int iterations = 0;
  double cost = 0, gap = 0, stop = 0;
  double step = 0;             // step the last line search accepted (0: none)
  int line_search_trials = 0;  // rollouts of the last line search
  double wall_s = 0;     // replan wall time (shift, binding, target update, solve)
  int node = 0;          // timeline index of the window's first node
  int window = 0;        // nodes in the window
  int points_used = 0;   // measured features used in the target update
  bool reseeded = false; // the window restarted from the reference instead of the shifted solution
};

class RecedingHorizonController final : public runtime::io::Controller {
 public:
  using Clock = std::chrono::steady_clock;

  /// Builds the task's models itself (allocates; set-up time).
  RecedingHorizonController(const Task& task, const RecedingHorizonOptions& options);
  /// Shares models already built (e.g. with an offline solve of the same task).
  RecedingHorizonController(const Task& task, std::shared_ptr<const TaskModels> models,
                            const RecedingHorizonOptions& options);

  /// Cold start at time t from state x: the window's nodes bound, the start state everywhere,
  /// quasi-static torques, reset_iter iterations. Allocation-free too, but not time-bounded.
  ReplanResult start(double t, const Eigen::VectorXd& x);
  /// Warm start from an offline plan of the same timeline (optional, instead of start()).
  void warmStart(double t, const Plan& plan);
  /// A whole-task plan of the same timeline (solveOffline) that seeds the nodes a shift brings
  /// into the window, the window after a failed solve, and reset(). Without one: the last
  /// state and control are repeated and quasi-static torques follow impacts. The controller
  /// re-solves its visual phase when the targets move (reference_replan_shift_m); reset()
  /// returns to this one.
  void setReference(std::shared_ptr<const Plan> plan);
  /// The receding-horizon step (no heap allocation). x_measured (nx); features in the task's
  /// point order (seen points only are used).
  ReplanResult replan(double t, const Eigen::Ref<const Eigen::VectorXd>& x_measured,
                      const runtime::io::ImageFeatures& features);
  /// Writes the current window's policy (impact nodes skipped): knot times, x*, u*, K.
  void writePolicy(runtime::io::Policy& out) const;

  // runtime::io::Controller
  const char* name() const noexcept override { return "talos_ddp_mpc"; }
  runtime::io::Policy make_policy() const override;
  void reset(const runtime::io::MeasuredState& x0) override;
  runtime::io::ReplanStatus replan(const runtime::io::MeasuredState& x, const runtime::io::ImageFeatures& features,
                                   runtime::io::Policy& out) override;
  runtime::io::ReplanReport last_report() const override { return report_; }

  const TaskModels& models() const { return *models_; }
  const runtime::SolverFDDP& solver() const { return *solver_; }
  runtime::SolverFDDP& solver() { return *solver_; }
  int windowNodes() const { return problem_->T(); }
  int windowStart() const { return i0_; }
  /// s by which the timeline runs ahead of the clock (the hand touched down early), 0 before.
  double timeShift() const { return time_shift_; }
  /// The window's target points (3 x 4, world; setWindowTargets) and the estimate of the shift
  /// of the task's points.
  const Eigen::Matrix3Xd& targetPoints() const { return points_W_; }
  const Eigen::Vector3d& targetShift() const { return target_shift_; }
  const RecedingHorizonOptions& options() const { return opt_; }
  /// The reference plan in use: setReference's, or its re-solve for moved targets.
  const std::shared_ptr<const Plan>& reference() const { return reference_; }
  int referenceUpdates() const { return reference_updates_; }

 private:
  void bindWindow(int i0);
  /// Window nodes [k_from, T]: states and controls from the reference plan (or, without one, the
  /// start state and quasi-static torques); no allocation.
  void seedFromReference(int k_from, const Eigen::Ref<const Eigen::VectorXd>& x_fallback);
  /// Fits the targets' shift from the camera's pose at the features' stamp (camera_poses_).
  /// Returns the points it used (none: fewer than two seen).
  int updateTargets(const runtime::io::ImageFeatures& f);
  /// x carried forward by delay s: q (+) (delay v + delay^2 / 2 a*), v + delay a*, a* the
  /// reference plan's acceleration at t (not the window's: see the .cpp). No allocation.
  void predictState(double t, double delay, const Eigen::VectorXd& x, Eigen::VectorXd& out);
  /// The window's visual targets: the estimate, or with a replanner, the estimate if it is within
  /// reference_replan_shift_m of the targets the reference was solved for and those targets
  /// otherwise (a window that servoed targets 10 cm from its reference's lost the robot before a
  /// re-solve came in).
  void setWindowTargets();
  /// The visual targets back to the task's points (unlearned), in the window's costs too.
  void restoreTaskTargets();
  /// Moves the timeline to the hand's measured touch-down (see touch_window_s), read from the
  /// measured state's frame placements (placements_, computed once per replan); true when it did.
  bool followTouchDown(double t);
  /// The timeline's node at time t: the first at or after t - dt / 2.
  int nodeAt(double t) const;
  double nodeTime(int i) const;
  ReplanResult result(const runtime::SolveResult& r, int points_used, Clock::time_point t0) const;

  Task task_;
  std::shared_ptr<const TaskModels> models_;
  RecedingHorizonOptions opt_;
  int T_max_ = 0;
  std::shared_ptr<runtime::ShootingProblem> problem_;
  std::unique_ptr<runtime::SolverFDDP> solver_;
  int i0_ = -1;
  std::shared_ptr<const Plan> reference_;
  bool failed_ = false;  // the last solve failed: the next replan re-seeds the window
  double hand_impact_t_ = -1;  // timeline time of the hand's impact node (< 0: none)
  double time_shift_ = 0;      // timeline time = clock time + time_shift_
  // target estimate
  Eigen::Matrix<double, 3, 4> pattern_W_;  // the task's points
  Eigen::Vector3d target_shift_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd points_W_;              // the window's: see setWindowTargets
  Eigen::Vector3d last_fit_shift_ = Eigen::Vector3d::Zero();
  bool fit_settled_ = false;  // the last two fits within 2 mm of each other
  // reference re-planning (reference_replan_shift_m)
  std::unique_ptr<ReferenceReplanner> replanner_;
  Eigen::Vector3d reference_shift_ = Eigen::Vector3d::Zero();  // the targets the reference is for
  Eigen::Vector3d requested_shift_ = Eigen::Vector3d::Zero();  // of the last re-solve requested
  double replan_requested_t_ = 0;
  int reference_updates_ = 0;
  double reference_solve_s_ = 0;
  int hand_impact_node_ = -1;
  std::shared_ptr<const TaskModels> retired_;  // the models before the last adoption, freed later
  std::shared_ptr<const Plan> task_reference_;        // setReference's, for reset()
  std::shared_ptr<const TaskModels> task_models_;
  /// Requests a re-solve of the reference for the current estimate, or adopts a finished one.
  /// Returns the timeline node an adopted re-solve starts at (from there the window's warm start
  /// is the old reference's), -1 if none was adopted.
  int updateReference(double t);
  Eigen::VectorXd placements_;  // of the last measured state
  CameraPoseHistory camera_poses_;  // of the measured states, for the features' exposure times
  Eigen::VectorXd x_start_, x_predicted_, dx_predict_;
  double compute_s_ = 0;  // the previous replan's wall time (latency_compensation)
  runtime::io::ReplanReport report_;  // of the last replan
};

}  // namespace mpc
