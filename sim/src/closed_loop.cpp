#include "sim/closed_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <thread>

#include "controller_thread.hpp"
#include "firmware_bridge/bus_config.hpp"
#include "run_outcome.hpp"
#include "run_recorder.hpp"
#include "sim/camera.hpp"
#include "sim/collision_boxes.hpp"
#include "sim/joint_drivers.hpp"
#include "sim/policy_follower.hpp"
#include "sim/robot_description.hpp"
#include "sim/srdf.hpp"
#include "sim/talos_model.hpp"
#include "sim/world.hpp"
#include "stopwatch.hpp"

namespace sim::talos {
namespace {

namespace io = runtime::io;

// Lock-step mode's controller: replan() runs with the world paused, and its policy reaches the
// loop after the output latency in sim time (the measured compute time, a fixed latency or the
// output schedule). Frames that arrive meanwhile wait.
class LockStepReplanner {
 public:
  LockStepReplanner(io::Controller& controller, const RunOptions& opt, const io::Policy& initial)
      : controller_(controller), opt_(opt), active_(initial), pending_(controller.make_policy()) {}

  // At a control tick at sim time t: the pending policy takes over once due; then, if idle,
  // replans from x and the waiting frame (nullptr: none). Returns whether it took the frame.
  bool tick(double t, const io::MeasuredState& x, const io::ImageFeatures* waiting, RunLog& log) {
    if (busy_ && t + 1e-12 >= ready_at_) {
      std::swap(active_, pending_);
      busy_ = false;
    }
    if (!waiting || busy_) return false;
    const auto t0 = Clock::now();
    const io::ReplanStatus st = controller_.replan(x, *waiting, pending_);
    const double ms = ms_since(t0);
    log.replans.push_back({t, ms, waiting->frame_id, int(st), controller_.last_report()});
    if (st != io::ReplanStatus::kFailed) {
      busy_ = true;
      ready_at_ = t + (opt_.output_latency_s >= 0 ? opt_.output_latency_s : std::max(ms * 1e-3, opt_.output_schedule_s));
      pending_.published_at = ready_at_;
    }
    return true;
  }
  const io::Policy& active() const { return active_; }  // the same object for the whole run

 private:
  io::Controller& controller_;
  const RunOptions& opt_;
  io::Policy active_, pending_;
  bool busy_ = false;
  double ready_at_ = 0.0;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double idx = p * double(v.size() - 1);
  const size_t lo = size_t(std::floor(idx)), hi = size_t(std::ceil(idx));
  return v[lo] + (idx - double(lo)) * (v[hi] - v[lo]);
}

// The replans' share of the metrics: latency percentiles, deadline misses (a replan longer than a
// frame period), failures and steps, the targets' estimate at the end.
void add_replan_metrics(const RunLog& log, const Eigen::Vector3d& target_shift, double frame_period_ms, Metrics& m) {
  std::vector<double> ms;
  for (const auto& r : log.replans) {
    ms.push_back(r.compute_ms);
    if (r.compute_ms > frame_period_ms) ++m.deadline_misses;
    if (r.status == int(io::ReplanStatus::kFailed)) ++m.failed_replans;
    if (r.report.line_search_trials > 0 && r.report.step == 0) ++m.replans_without_step;
  }
  m.replans = int(log.replans.size());
  if (!log.replans.empty()) {
    const auto& d = log.replans.back().report.target_shift;
    m.target_estimate_error_m = (Eigen::Vector3d(d[0], d[1], d[2]) - target_shift).norm();
    m.reference_updates = log.replans.back().report.reference_updates;
    m.reference_solve_s = log.replans.back().report.reference_solve_s;
  }
  m.replan_ms_p50 = percentile(ms, 0.5);
  m.replan_ms_p99 = percentile(ms, 0.99);
  m.replan_ms_max = ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end());
}

}  // namespace

RunInputs load_run_inputs(const DataPaths& paths, const std::string& bus_config) {
  return {load_robot_description(paths.urdf), load_collision_boxes(paths.collision_boxes), load_srdf(paths.srdf),
          fb::load_config(bus_config, paths.urdf)};
}

Metrics run_closed_loop(const Scenario& sc, io::Controller& controller, const RunOptions& opt, const RunInputs& inputs,
                        RunLog& log) {
  const std::vector<std::string> joints = joint_names();
  World world(inputs.robot, inputs.boxes, &inputs.srdf, sc.world, joints);
  JointDriverBank drivers(inputs.bus, joints);
  std::vector<Eigen::Vector3d> points = sc.points_W;
  for (auto& p : points) p += sc.target_shift;
  Camera camera(sc.camera, points);
  PolicyFollower follower(drivers.joint_limits());
  RunRecorder recorder(sc, inputs.robot, joints, points, log);

  // Start standing: the posture with its soles on the floor, at rest.
  Eigen::VectorXd q = srdf_posture(inputs.srdf, sc.posture), v = Eigen::VectorXd::Zero(nv);
  q[2] -= sole_height(q);
  world.set_state(q, v);

  Metrics m;
  for (const auto& [a, b] : world.disable_self_contacts_at_rest()) m.self_pairs_disabled_at_rest.push_back(a + "/" + b);
  m.n_points = int(points.size());
  m.base_height_min = q[2];
  RunOutcome outcome(world, sc);
  const double dt = sc.world.dt;
  const double duration = opt.duration > 0 ? opt.duration : sc.duration;
  const long steps = std::lround(duration / dt);
  const long ctrl_every = std::max(1L, std::lround(1.0 / (sc.control_rate_hz * dt)));
  const long log_every = std::max(1L, std::lround(1.0 / (opt.log_rate_hz * dt)));
  const double frame_period_ms = 1000.0 / sc.camera.rate_hz;
  const int push_body = sc.push_force.norm() > 0 ? 0 : -1;

  io::MeasuredState x(nq, nv, nj);
  x.q = q;
  x.v = v;
  x.valid = true;
  controller.reset(x);
  io::Policy initial = controller.make_policy();
  io::ImageFeatures features, waiting;
  camera.project_all(recorder.camera_pose(world), features);
  {
    const auto t0 = Clock::now();
    if (controller.replan(x, features, initial) == io::ReplanStatus::kFailed)
      throw std::runtime_error(fmt::format("controller '{}' failed its initial plan", controller.name()));
    m.initial_plan_ms = ms_since(t0);
  }
  drivers.enable(0);

  log.rows.assign(size_t(steps / log_every + 1), std::vector<double>(log.columns.size(), 0.0));
  log.replans.clear();
  log.replans.reserve(size_t(duration * sc.camera.rate_hz) + 16);
  size_t n_rows = 0;

  std::vector<fb::Setpoint> setpoints(static_cast<size_t>(nj));
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(nj);
  bool have_waiting = false;
  std::optional<LockStepReplanner> lockstep;
  std::optional<ControllerThread> wall;
  if (opt.clock == ClockMode::kWallClock)
    wall.emplace(controller, x, features, initial, log.replans.capacity());
  else
    lockstep.emplace(controller, opt, initial);
  const io::Policy* use = lockstep ? &lockstep->active() : &initial;

  const auto wall0 = Clock::now();
  for (long i = 0; i < steps; ++i) {
    const double t = double(i) * dt;
    world.get_state(q, v);
    camera.update(t, recorder.camera_pose(world));
    if (i % ctrl_every == 0) {
      x.t = t;
      x.q = q;
      x.v = v;
      x.tau = tau;
      if (camera.poll(features)) {
        waiting = features;
        have_waiting = true;
      }
      if (wall) {
        if (have_waiting) wall->request(x, waiting);
        have_waiting = false;
        if (const io::Policy* p = wall->newest_policy()) use = p;
      } else if (lockstep->tick(t, x, have_waiting ? &waiting : nullptr, log)) {
        have_waiting = false;
      }
      if (follower.evaluate(*use, t, q, v, setpoints)) drivers.send(t, setpoints);
    }
    drivers.step(uint64_t(std::llround(t * 1e6)), q.tail(nj), v.tail(nj), tau);
    const bool pushing = push_body >= 0 && t >= sc.push_time && t < sc.push_time + sc.push_duration;
    world.step(tau, pushing ? push_body : -1, sc.push_force);
    outcome.after_step(world, m);
    if (i % log_every == 0 && n_rows < log.rows.size())
      recorder.record(t, q, follower.q_ref(), t - use->state_stamp, world, outcome, log.rows[n_rows++]);
    if (wall) std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(t + dt));
    if (m.fell && world.time() > m.fall_time + 0.5) break;  // no point simulating the robot on the floor
  }
  m.wall_time = std::chrono::duration<double>(Clock::now() - wall0).count();
  if (wall) log.replans = wall->stop();
  log.rows.resize(n_rows);
  m.sim_time = world.time();
  m.sim_realtime_factor = m.sim_time / m.wall_time;

  // Outcome at the end of the run.
  recorder.measure_end(world, log, m);
  outcome.measure_end(world, m);
  add_replan_metrics(log, sc.target_shift - sc.planned_target_shift, frame_period_ms, m);
  m.frames = camera.frames_captured();
  m.frames_dropped = camera.frames_dropped();
  m.task_success = !m.fell && m.visual_error_px_final < sc.success_visual_px &&
                   m.hand_position_error_m < sc.success_hand_m && m.hand_force_final_n > sc.success_hand_force_n;
  return m;
}

}  // namespace sim::talos
