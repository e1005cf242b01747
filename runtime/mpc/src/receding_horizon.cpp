#include "mpc/receding_horizon.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mpc {

namespace {
// Impact nodes that may fall inside one window (the window keeps a fixed node count, so the
// solver's arrays never change length: T = horizon / dt + this).
constexpr int kImpactSlack = 2;
// Two successive fits of the targets' shift this close (m) count as settled: a re-solve may be
// requested for it.
constexpr double kFitSettledM = 2e-3;
}  // namespace

RecedingHorizonController::RecedingHorizonController(const Task& task, const RecedingHorizonOptions& options)
    : RecedingHorizonController(task,
                                std::make_shared<const TaskModels>(buildTaskModels(task, {.torque_limits = options.box})),
                                options) {}

RecedingHorizonController::RecedingHorizonController(const Task& task, std::shared_ptr<const TaskModels> models,
                                                     const RecedingHorizonOptions& options)
    : task_(task), models_(std::move(models)), opt_(options) {
  if (opt_.horizon_s < task_.dt) throw std::invalid_argument("RecedingHorizonOptions::horizon_s is below one node");
  T_max_ = static_cast<int>(std::lround(opt_.horizon_s / task_.dt)) + kImpactSlack;
  const int N = models_->timeline.size();
  std::vector<std::shared_ptr<const runtime::ActionModel>> window;
  for (int k = 0; k < T_max_; ++k) window.push_back(models_->running[std::min(k, N - 1)]);
  problem_ = std::make_shared<runtime::ShootingProblem>(models_->x0, window, models_->terminal[std::min(T_max_, N)],
                                                        models_->nuMax());
  runtime::SolverOptions so;
  so.threads = opt_.threads;
  so.th_stop = opt_.th_stop;
  so.final_backward = opt_.final_backward;
  so.stats_capacity = std::max(opt_.reset_iter, opt_.max_iter) + 1;
  solver_ = opt_.box ? std::make_unique<runtime::SolverBoxFDDP>(problem_, so)
                     : std::make_unique<runtime::SolverFDDP>(problem_, so);
  for (int i = 0; i < 4; ++i) pattern_W_.col(i) = task_.visual.points_W[i];
  points_W_.resize(3, 4);
  restoreTaskTargets();
  placements_.resize(12 * models_->robot->nFrames());
  x_start_ = models_->x0;
  x_predicted_ = models_->x0;
  dx_predict_ = Eigen::VectorXd::Zero(models_->state->ndx());
  hand_impact_node_ = models_->timeline.impactOf(task_.hand_contact_name);
  if (hand_impact_node_ >= 0) hand_impact_t_ = models_->timeline.node(hand_impact_node_).t;
}

void RecedingHorizonController::restoreTaskTargets() {
  target_shift_.setZero();
  reference_shift_.setZero();
  requested_shift_.setZero();
  last_fit_shift_.setZero();
  fit_settled_ = false;
  points_W_ = pattern_W_;
  models_->visual->setPoints(points_W_);
}

bool RecedingHorizonController::followTouchDown(double t) {
  const double tl = t + time_shift_;
  if (hand_impact_t_ < 0 || opt_.touch_window_s <= 0 || tl >= hand_impact_t_ || tl < hand_impact_t_ - opt_.touch_window_s)
    return false;
  if (std::abs(placements_[12 * models_->hand_frame + 2] - task_.table.top_height) > opt_.touch_tolerance_m) return false;
  time_shift_ = hand_impact_t_ - t;
  return true;
}

int RecedingHorizonController::nodeAt(double t) const {
  return models_->timeline.indexAt(t - 0.5 * task_.dt);  // a clock a rounding off a node's time finds it
}

double RecedingHorizonController::nodeTime(int i) const {
  const Timeline& tl = models_->timeline;
  return i < tl.size() ? tl.node(i).t : tl.duration() + (i - tl.size()) * task_.dt;
}

void RecedingHorizonController::bindWindow(int i0) {
  const int N = models_->timeline.size();
  for (int k = 0; k < T_max_; ++k) problem_->setNode(k, models_->running[std::min(i0 + k, N - 1)]);
  problem_->setTerminal(models_->terminal[std::min(i0 + T_max_, N)]);
}

void RecedingHorizonController::setReference(std::shared_ptr<const Plan> plan) {
  const int N = models_->timeline.size();
  if (plan && (static_cast<int>(plan->xs.size()) != N + 1 || static_cast<int>(plan->us.size()) != N))
    throw std::invalid_argument("RecedingHorizonController::setReference: the plan is not of the task's timeline");
  reference_ = std::move(plan);
  task_reference_ = reference_;
  task_models_ = models_;
  if (reference_ && opt_.reference_replan_shift_m > 0 && !replanner_)
    replanner_ = std::make_unique<ReferenceReplanner>(
        task_, models_->timeline, models_->robot,
        PlanOptions{.threads = 1, .max_iter = opt_.reference_replan_iterations, .box = opt_.box},
        ReSolveOptions{.coarsening = opt_.reference_replan_coarsening});
}

void RecedingHorizonController::seedFromReference(int k_from, const Eigen::Ref<const Eigen::VectorXd>& x_fallback) {
  const int N = models_->timeline.size();
  for (int k = k_from; k <= T_max_; ++k) {
    const int i = std::min(i0_ + k, N);
    if (reference_)
      solver_->xsMutable(k) = reference_->xs[i];
    else
      solver_->xsMutable(k) = x_fallback;
    if (k < T_max_ && problem_->nu(k) > 0)
      solver_->usMutable(k) = (reference_ ? reference_->us : models_->u_guess)[std::min(i, N - 1)];
  }
  solver_->setFeasible(false);
}

ReplanResult RecedingHorizonController::start(double t, const Eigen::VectorXd& x) {
  const auto t0 = Clock::now();
  const int N = models_->timeline.size();
  time_shift_ = 0;
  camera_poses_.clear();
  i0_ = std::min(nodeAt(t), N - 1);
  bindWindow(i0_);
  problem_->setX0(x);
  seedFromReference(0, x);
  solver_->xsMutable(0) = x;
  solver_->clearSteps();
  solver_->options().n_alphas = runtime::SolverOptions{}.n_alphas;  // a cold start: the full range of steps
  return result(solver_->solve(opt_.reset_iter), 0, t0);
}

ReplanResult RecedingHorizonController::result(const runtime::SolveResult& r, int points_used,
                                               Clock::time_point t0) const {
  ReplanResult out;
  out.status = r.status;
  out.iterations = r.iterations;
  out.cost = r.cost;
  out.gap = r.gap;
  out.stop = r.stop;
  out.node = i0_;
  out.window = T_max_;
  out.points_used = points_used;
  // The last iteration that ran a line search (a converged solve ends with a check that does not).
  for (int i = solver_->statsCount() - 1; i >= 0; --i)
    if (solver_->stats(i).line_search_trials > 0) {
      out.step = solver_->stats(i).alpha;
      out.line_search_trials = solver_->stats(i).line_search_trials;
      break;
    }
  out.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

void RecedingHorizonController::warmStart(double t, const Plan& plan) {
  const int N = models_->timeline.size();
  i0_ = std::min(nodeAt(t), N - 1);
  bindWindow(i0_);
  problem_->setX0(plan.xs[i0_]);
  for (int k = 0; k <= T_max_; ++k) solver_->xsMutable(k) = plan.xs[std::min(i0_ + k, N)];
  for (int k = 0; k < T_max_; ++k)
    if (problem_->nu(k) > 0) solver_->usMutable(k) = plan.us[std::min(i0_ + k, N - 1)];
  solver_->setFeasible(false);
}

int RecedingHorizonController::updateTargets(const runtime::io::ImageFeatures& f) {
  if (opt_.target_gain <= 0) return 0;
  Eigen::Vector3d p_WC;
  Eigen::Matrix3d R_WC;
  camera_poses_.at(f.stamp, p_WC, R_WC);
  const TargetShiftFit fit = fitTargetShift(task_.camera, p_WC, R_WC, pattern_W_, f, target_shift_);
  if (!fit.ok) return 0;
  fit_settled_ = fit.points == 4 && (fit.shift - last_fit_shift_).norm() < kFitSettledM;
  last_fit_shift_ = fit.shift;
  target_shift_ += opt_.target_gain * (fit.shift - target_shift_);
  setWindowTargets();
  return fit.points;
}

void RecedingHorizonController::setWindowTargets() {
  Eigen::Vector3d d = target_shift_ - reference_shift_;
  // Beyond the re-solve's threshold the window keeps its reference's targets until the re-solved
  // reference comes in: servoing the threshold's 2 cm towards targets 10 cm off from the first
  // sighting to the adoption, over the touch-down, multiplied the window's cost twentyfold.
  if (replanner_ && d.norm() > opt_.reference_replan_shift_m) d.setZero();
  points_W_ = pattern_W_.colwise() + (reference_shift_ + d);
  models_->visual->setPoints(points_W_);
}

ReplanResult RecedingHorizonController::replan(double t, const Eigen::Ref<const Eigen::VectorXd>& x_measured,
                                               const runtime::io::ImageFeatures& features) {
  const auto t0 = Clock::now();
  if (!x_measured.allFinite() || !std::isfinite(t)) {
    ReplanResult bad;  // a corrupt measurement: the window and the previous policy stay as they are
    bad.status = runtime::SolverStatus::InvalidArgument;
    bad.node = i0_;
    bad.window = T_max_;
    return bad;
  }
  const int N = models_->timeline.size();
  models_->robot->frame_placements(x_measured.data(), placements_.data());  // q leads x
  const int c = models_->camera_frame;
  camera_poses_.add(t, placements_.segment<3>(12 * c), Eigen::Map<const Eigen::Matrix3d>(placements_.data() + 12 * c + 3));
  const bool touched_down = followTouchDown(t);
  const int i0 = std::min(nodeAt(t + time_shift_), N - 1);
  const int n = i0 - i0_;
  // A touch-down that moved the timeline makes the previous solution one of the skipped time:
  // its states from the impact on are where the robot would have been later (the head 0.4 rad
  // on), and a policy towards them jolts the robot off its new contact. The reference plan's are
  // where it should be from the impact on.
  const bool jumped = reference_ && touched_down;
  const bool reseed = i0_ < 0 || n < 0 || n >= T_max_ || failed_ || jumped;
  if (reseed) {
    // No usable previous solution (first call, time went back, a gap longer than the window, the
    // last solve failed, or a touch-down jump): restart the window from the reference (or the
    // measured state).
    i0_ = i0;
    bindWindow(i0_);
    seedFromReference(0, x_measured);
    failed_ = false;
  } else if (n > 0) {
    solver_->shift(n);
    i0_ = i0;
    bindWindow(i0_);
    if (reference_) {
      seedFromReference(T_max_ - n, x_measured);
    } else {
      // The shifted-in tail repeats the last control; after an impact node (no control) use
      // the quasi-static torques of the node's contact set instead.
      for (int k = T_max_ - n; k < T_max_; ++k)
        if (problem_->nu(k) > 0 && (k == 0 || problem_->nu(k - 1) == 0))
          solver_->usMutable(k) = models_->u_guess[std::min(i0_ + k, N - 1)];
    }
  }
  // The window starts at the measured state, so the policy's first knot is where the robot is;
  // the mismatch with the previous prediction becomes the gap after the first node. Left at node
  // 0, a short step (x (+) (alpha - 1) gap) would keep most of it as the policy's nominal start.
  problem_->setX0(x_measured);
  solver_->xsMutable(0) = x_measured;
  solver_->setFeasible(false);
  const int used = updateTargets(features);
  if (const int i_resolved = updateReference(t); i_resolved >= 0) {
    // A re-solved reference came in. Where the window reaches into the re-solved part, its warm
    // start followed the old reference, whose camera is centimetres from the new targets where
    // their weight has ramped in: at x - 10 cm its image cost was 35 times the window's before,
    // and one iteration's step from it jolted the robot. That part restarts from the new one.
    const int k_from = std::max(i_resolved - i0_, 0);
    seedFromReference(k_from, x_measured);
    if (k_from == 0) solver_->xsMutable(0) = x_measured;
  }
  const Clock::time_point deadline =
      opt_.deadline_s > 0
          ? t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt_.deadline_s))
          : Clock::time_point::max();
  solver_->options().n_alphas = opt_.line_search_steps;
  const runtime::SolveResult r = solver_->solve(opt_.max_iter, deadline);
  failed_ = r.status == runtime::SolverStatus::RegularizationLimit || r.status == runtime::SolverStatus::NumericalFailure;
  ReplanResult out = result(r, used, t0);
  out.reseeded = reseed;
  report_ = {out.iterations, out.step, out.line_search_trials, out.cost, out.gap,
             {target_shift_.x(), target_shift_.y(), target_shift_.z()}, reference_updates_,
             reference_solve_s_};
  return out;
}

int RecedingHorizonController::updateReference(double t) {
  if (!replanner_ || !reference_) return -1;
  if (replanner_->busy()) {
    const bool due = opt_.reference_replan_delay_s < 0 ? replanner_->ready()
                                                        : t >= replan_requested_t_ + opt_.reference_replan_delay_s;
    if (!due) return -1;
    ReferenceUpdate u = replanner_->take();
    if (!u.plan) {  // failed: the reference stays, and the next settled estimate asks again
      requested_shift_ = reference_shift_;
      return -1;
    }
    retired_ = std::move(models_);  // freed at the next adoption, not on the replan's path
    models_ = std::move(u.tracking);
    reference_ = std::move(u.plan);
    reference_shift_ = u.shift;
    setWindowTargets();
    ++reference_updates_;
    reference_solve_s_ = u.wall_s;
    bindWindow(i0_);
    return u.from;
  }
  if (!fit_settled_ || (last_fit_shift_ - requested_shift_).norm() < opt_.reference_replan_shift_m) return -1;
  // From the node where the result will be adopted: until then the robot tracks the current
  // reference, so that is where the re-solved one has to start (from the request's node, the
  // adopted reference had moved on from the robot by the delay's worth of motion).
  const Timeline& tl = models_->timeline;
  const int i_adopt = tl.indexAt(nodeTime(i0_) + std::max(opt_.reference_replan_delay_s, 0.0));
  const int i_from = std::max(i_adopt, hand_impact_node_ + 1);
  if (i_from >= tl.size()) return -1;
  if (replanner_->request(reference_, reference_shift_, i_from, last_fit_shift_)) {
    requested_shift_ = last_fit_shift_;
    replan_requested_t_ = t;
  }
  return -1;
}

void RecedingHorizonController::writePolicy(runtime::io::Policy& out) const {
  const int nq = models_->robot->nq, nv = models_->robot->nv;
  int j = 0;
  for (int k = 0; k < T_max_ && j < out.max_knots(); ++k) {
    if (problem_->nu(k) == 0) continue;  // impact nodes are instantaneous
    const Eigen::VectorXd& x = solver_->xs(k);
    out.t[j] = nodeTime(i0_ + k) - time_shift_;
    out.q.col(j) = x.head(nq);
    out.v.col(j) = x.tail(nv);
    out.u.col(j) = solver_->us(k);
    out.K[j] = opt_.feedback_gain * solver_->K(k);
    ++j;
  }
  out.n_knots = j;
}

runtime::io::Policy RecedingHorizonController::make_policy() const {
  const auto& r = *models_->robot;
  return runtime::io::Policy(r.nq, r.nv, r.nu, T_max_);
}

void RecedingHorizonController::reset(const runtime::io::MeasuredState& x0) {
  // A new run: nothing learned in the last one carries over (targets and the reference re-solved
  // for them, compute time, failure).
  if (replanner_ && replanner_->busy()) replanner_->take();
  if (task_models_) {
    models_ = task_models_;
    reference_ = task_reference_;
  }
  reference_updates_ = 0;
  reference_solve_s_ = 0;
  restoreTaskTargets();
  compute_s_ = 0;
  failed_ = false;
  x_start_.head(x0.q.size()) = x0.q;
  x_start_.tail(x0.v.size()) = x0.v;
  start(x0.t, x_start_);
}

void RecedingHorizonController::predictState(double t, double delay, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  const int nv = models_->robot->nv;
  // The velocity changes by the reference plan's acceleration at t (none without a plan, or
  // across an impact). Not the window's: its states start at the last prediction, so their
  // accelerations carry that prediction's error (the first interval's gap, and the controls that
  // close it), and read back into the next prediction the error grew without bound once the
  // replans came closer together than the delay.
  auto dq = dx_predict_.head(nv);
  auto dv = dx_predict_.tail(nv);
  dv.setZero();
  const int N = models_->timeline.size();
  const int i = nodeAt(t + time_shift_);
  if (reference_ && i + 1 < N && !models_->timeline.node(i).impulse && !models_->timeline.node(i + 1).impulse)
    dv = (delay / task_.dt) * (reference_->xs[i + 1].tail(nv) - reference_->xs[i].tail(nv));
  dq = delay * x.tail(nv) + 0.5 * delay * dv;
  models_->state->integrate(x, dx_predict_, out);
}

runtime::io::ReplanStatus RecedingHorizonController::replan(const runtime::io::MeasuredState& x,
                                                            const runtime::io::ImageFeatures& features,
                                                            runtime::io::Policy& out) {
  x_start_.head(x.q.size()) = x.q;
  x_start_.tail(x.v.size()) = x.v;
  const double delay = !opt_.latency_compensation || i0_ < 0 ? 0.0
                      : opt_.compensated_delay_s >= 0 ? opt_.compensated_delay_s
                                                      : compute_s_;
  if (delay > 0) predictState(x.t, delay, x_start_, x_predicted_);
  const ReplanResult r = replan(x.t + delay, delay > 0 ? x_predicted_ : x_start_, features);
  compute_s_ = r.wall_s;
  if (r.status == runtime::SolverStatus::NumericalFailure || r.status == runtime::SolverStatus::InvalidArgument ||
      r.status == runtime::SolverStatus::RegularizationLimit)
    return runtime::io::ReplanStatus::kFailed;  // the caller keeps its previous policy
  writePolicy(out);
  out.state_stamp = x.t;
  out.frame_id = features.frame_id;
  return r.status == runtime::SolverStatus::Converged ? runtime::io::ReplanStatus::kOk
                                                      : runtime::io::ReplanStatus::kNotConverged;
}

}  // namespace mpc
