#include "sim/closed_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <string_view>
#include <thread>

#include "firmware_bridge/bus_config.hpp"
#include "sim/camera.hpp"
#include "sim/collision_boxes.hpp"
#include "sim/joint_drivers.hpp"
#include "sim/policy_follower.hpp"
#include "sim/robot_description.hpp"
#include "sim/srdf.hpp"
#include "sim/talos_model.hpp"
#include "sim/world.hpp"

namespace sim::talos {
namespace {

using Clock = std::chrono::steady_clock;
namespace io = runtime::io;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// What the sim thread hands the controller thread in wall-clock mode.
struct ReplanRequest {
  io::MeasuredState x;
  io::ImageFeatures features;
};

// Per-step outcome bookkeeping: falls, hand force, foot slip.
class Outcome {
 public:
  Outcome(const World& w, const Scenario& sc)
      : sc_(sc),
        force_10ms_(size_t(std::max(1L, std::lround(0.01 / sc.world.dt))), Eigen::Vector3d::Zero()),
        hand_force_window_(size_t(std::max(1L, std::lround(0.05 / sc.world.dt))), 0.0) {
    allowed_.assign(w.robot().bodies.size(), 0);
    hand_.assign(w.robot().bodies.size(), 0);
    for (int b : w.subtree_bodies(sc.hand_link)) allowed_[size_t(b)] = hand_[size_t(b)] = 1;
    for (const auto& f : sc.foot_links) {
      feet_.push_back({w.robot().link(f), w.body_of_link(f)});
      allowed_[size_t(feet_.back().body)] = 1;
    }
  }

  void after_step(const World& w, Metrics& m) {
    hand_force_.setZero();
    for (auto& f : feet_) f.fz = 0.0, f.touching = false;
    bool self = false;
    for (const ContactRecord& c : w.contacts()) {
      if (c.env == Env::kRobot) {
        self = true;
        continue;
      }
      if (!allowed_[size_t(c.body)] && !m.fell) {
        m.fell = true;
        m.fall_time = w.time();
        m.fall_reason = fmt::format("{} touched the {} at ({:.3f}, {:.3f}, {:.3f})", w.robot().bodies[size_t(c.body)].name,
                                    c.env == Env::kFloor ? "floor" : "table", c.position.x(), c.position.y(),
                                    c.position.z());
      }
      if (hand_[size_t(c.body)] && c.env == Env::kTable) hand_force_ += c.force_on_body;
      for (auto& f : feet_)
        if (f.body == c.body) f.touching = true, f.fz += c.force_on_body.z();
    }
    m.self_contact_steps += self ? 1 : 0;
    for (auto& f : feet_) {
      const Eigen::Vector2d xy = (w.body_pose(f.body) * f.placement.X_body_link).translation().head<2>();
      if (f.touching && !f.was_touching) f.anchor = xy;
      if (f.touching) m.foot_slip_m = std::max(m.foot_slip_m, (xy - f.anchor).norm());
      f.was_touching = f.touching;
    }
    const double fn = hand_force_.norm();
    if (fn > 0.0 && m.hand_touchdown_time < 0.0) m.hand_touchdown_time = w.time();
    if (fn > m.hand_force_peak_n) {
      m.hand_force_peak_n = fn;
      m.hand_force_peak_time = w.time();
    }
    // As a wrist force sensor sampling at 100 Hz would see it: the mean over the last 10 ms.
    Eigen::Vector3d& oldest = force_10ms_[force_i_++ % force_10ms_.size()];
    force_sum_ += hand_force_ - oldest;
    oldest = hand_force_;
    m.hand_force_peak_10ms_n = std::max(m.hand_force_peak_10ms_n, force_sum_.norm() / double(force_10ms_.size()));
    // Final force: mean over the last 50 ms of the run (contact forces chatter step to step).
    hand_force_window_[size_t(window_i_++ % hand_force_window_.size())] = fn;
    clearance_ = 0.0;
    if (!m.fell) {
      const TableClearance c = w.table_clearance(allowed_);
      clearance_ = c.distance;
      if (c.distance < m.table_clearance_min_m) {
        m.table_clearance_min_m = c.distance;
        clearance_body_ = c.body;  // named at the end: a string here would allocate in the loop
        m.table_clearance_time = w.time();
      }
    }
    const double base_z = w.body_pose(0).translation().z();
    m.base_height_min = std::min(m.base_height_min, base_z);
    if (base_z < sc_.fall_base_height && !m.fell) {
      m.fell = true;
      m.fall_time = w.time();
      m.fall_reason = fmt::format("base height {:.3f} m < {:.2f} m", base_z, sc_.fall_base_height);
    }
  }
  double final_hand_force() const {
    const size_t n = std::min(window_i_, hand_force_window_.size());
    double s = 0.0;
    for (size_t i = 0; i < n; ++i) s += hand_force_window_[i];
    return n ? s / double(n) : 0.0;
  }
  const Eigen::Vector3d& hand_force() const { return hand_force_; }
  double foot_fz(int i) const { return feet_[size_t(i)].fz; }
  int clearance_body() const { return clearance_body_; }
  double clearance() const { return clearance_; }  // the last step's (0 after a fall)

 private:
  struct Foot {
    LinkPlacement placement;
    int body;
    Eigen::Vector2d anchor = Eigen::Vector2d::Zero();
    bool touching = false, was_touching = false;
    double fz = 0.0;
  };
  const Scenario& sc_;
  std::vector<char> allowed_, hand_;
  std::vector<Foot> feet_;
  Eigen::Vector3d hand_force_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> force_10ms_;  // the hand force's last 10 ms, a ring
  Eigen::Vector3d force_sum_ = Eigen::Vector3d::Zero();
  size_t force_i_ = 0;
  std::vector<double> hand_force_window_;  // the hand's normal force over the last 50 ms, a ring
  size_t window_i_ = 0;
  int clearance_body_ = -1;
  double clearance_ = 0.0;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double idx = p * double(v.size() - 1);
  const size_t lo = size_t(std::floor(idx)), hi = size_t(std::ceil(idx));
  return v[lo] + (idx - double(lo)) * (v[hi] - v[lo]);
}

// Visual error of point i at the true camera pose: |projection - desired| (px); a point behind
// the camera counts as 1e4 px.
double point_error(const CameraConfig& cam, const Eigen::Isometry3d& X_CW, const Eigen::Vector3d& p_W,
                   const Eigen::Vector2d& desired, bool& seen) {
  double u = 0, v = 0;
  const Eigen::Vector3d p_C = X_CW * p_W;
  seen = project_point(cam, p_C, u, v);
  if (!(p_C.z() > cam.min_depth)) return 1e4;
  return (Eigen::Vector2d(u, v) - desired).norm();
}

// The log's columns (the last 2 n_points: each point's visual error and seen flag); returns the
// configuration indices of the head's joints, logged with their references.
std::vector<int> layout_log_columns(const std::vector<std::string>& joints, int n_points, RunLog& log) {
  log.columns = {"t",          "base_x",     "base_y",     "base_z",  "com_x",   "com_y",   "com_z",
                 "com_ref_x",  "com_ref_y",  "com_ref_z",  "hand_x",  "hand_y",  "hand_z",  "hand_ref_x",
                 "hand_ref_y", "hand_ref_z", "hand_fx",    "hand_fy", "hand_fz", "lfoot_fz", "rfoot_fz",
                 "plan_age",   "lsole_x",    "lsole_z",    "rsole_x", "rsole_z", "base_roll", "base_pitch",
                 "base_roll_ref", "base_pitch_ref", "hand_axis_x", "hand_axis_y", "hand_yaw", "hand_yaw_ref",
                 "table_clearance"};
  // The light head (the camera's pan and tilt): measured and the policy's.
  std::vector<int> head_q;
  for (int j = 0; j < nj; ++j)
    if (joints[size_t(j)].rfind("head_", 0) == 0) {
      head_q.push_back(nq - nj + j);
      std::string name = joints[size_t(j)];
      if (name.ends_with("_joint")) name.resize(name.size() - std::string_view("_joint").size());
      log.columns.push_back(name);
      log.columns.push_back(name + "_ref");
    }
  for (int i = 0; i < n_points; ++i) {
    log.columns.push_back(fmt::format("vis_err_{}", i));
    log.columns.push_back(fmt::format("seen_{}", i));
  }
  return head_q;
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

RunInputs load_run_inputs(const RunOptions& opt) {
  return {load_robot_description(opt.urdf), load_collision_boxes(opt.collision_boxes), load_srdf(opt.srdf),
          fb::load_config(opt.bus_config, opt.urdf)};
}

Metrics run_closed_loop(const Scenario& sc, io::Controller& controller, const RunOptions& opt, const RunInputs& inputs,
                        RunLog& log) {
  const RobotDescription& robot = inputs.robot;
  const Srdf& srdf = inputs.srdf;
  const std::vector<std::string> joints = joint_names();
  World world(robot, inputs.boxes, &srdf, sc.world, joints);
  JointDriverBank drivers(inputs.bus, joints);
  std::vector<Eigen::Vector3d> points = sc.points_W;
  for (auto& p : points) p += sc.target_shift;
  Camera camera(sc.camera, points);
  PolicyFollower follower(drivers.joint_limits());
  const LinkPlacement cam_link = robot.link(sc.camera_link), hand_link = robot.link(sc.hand_link);
  const std::string hand_frame = contact_frame(sc.hand_contact);
  const Eigen::Vector3d hand_point = point_in_frame(hand_frame, sc.hand_link);
  const int hand_frame_index = frame_index(hand_frame);
  const int sole_frame_index[2] = {frame_index("left_sole_link"), frame_index("right_sole_link")};
  const int n_points = int(points.size());

  // Start standing: the posture with its soles on the floor, at rest.
  Eigen::VectorXd q = srdf_posture(srdf, opt.srdf, sc.posture), v = Eigen::VectorXd::Zero(nv);
  q[2] -= sole_height(q);
  world.set_state(q, v);

  Metrics m;
  for (const auto& [a, b] : world.disable_self_contacts_at_rest()) m.self_pairs_disabled_at_rest.push_back(a + "/" + b);
  m.n_points = n_points;
  m.base_height_min = q[2];
  Outcome outcome(world, sc);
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
  io::Policy active = controller.make_policy(), pending = active;
  io::ImageFeatures features, waiting;
  camera.project_all(world.body_pose(cam_link.body) * cam_link.X_body_link, features);
  {
    const auto t0 = Clock::now();
    if (controller.replan(x, features, active) == io::ReplanStatus::kFailed)
      throw std::runtime_error(fmt::format("controller '{}' failed its initial plan", controller.name()));
    m.initial_plan_ms = ms_since(t0);
  }
  drivers.enable(0);

  // Log layout, rows preallocated.
  const std::vector<int> head_q = layout_log_columns(joints, n_points, log);
  log.rows.assign(size_t(steps / log_every + 1), std::vector<double>(log.columns.size(), 0.0));
  log.replans.clear();
  log.replans.reserve(size_t(duration * sc.camera.rate_hz) + 16);
  size_t n_rows = 0;

  std::vector<fb::Setpoint> setpoints(static_cast<size_t>(nj));
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(nj), com(3), Jcom(3 * nv), com_ref(3);
  Eigen::VectorXd placements_ref(12 * robots::talos::n_frames), placements(12 * robots::talos::n_frames);
  bool busy = false, have_waiting = false;
  double ready_at = 0.0;

  // Wall-clock mode: the controller on its own thread.
  const bool wall = opt.clock == ClockMode::kWallClock;
  io::LatestBox<ReplanRequest> requests(ReplanRequest{x, features});
  io::PolicyBox policies(active);
  std::atomic<bool> stop{false};
  std::vector<RunLog::Replan> thread_replans;
  thread_replans.reserve(log.replans.capacity());
  std::thread worker;
  if (wall) {
    worker = std::thread([&] {
      while (!stop.load(std::memory_order_acquire)) {
        if (!requests.update()) {
          std::this_thread::sleep_for(std::chrono::microseconds(200));
          continue;
        }
        const ReplanRequest& r = requests.read();
        const auto t0 = Clock::now();
        io::Policy& out = policies.writer();
        const io::ReplanStatus st = controller.replan(r.x, r.features, out);
        const double ms = ms_since(t0);
        thread_replans.push_back({r.x.t, ms, r.features.frame_id, int(st), controller.last_report()});
        if (st != io::ReplanStatus::kFailed) policies.publish();
      }
    });
  }
  const io::Policy* use = &active;

  const auto wall0 = Clock::now();
  for (long i = 0; i < steps; ++i) {
    const double t = double(i) * dt;
    world.get_state(q, v);
    camera.update(t, world.body_pose(cam_link.body) * cam_link.X_body_link);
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
        if (have_waiting) {
          ReplanRequest& r = requests.writer();
          r.x = x;
          r.features = waiting;
          requests.publish();
          have_waiting = false;
        }
        if (policies.update()) use = &policies.read();
      } else {
        if (busy && t + 1e-12 >= ready_at) {
          std::swap(active, pending);
          busy = false;
        }
        if (have_waiting && !busy) {
          const auto t0 = Clock::now();
          const io::ReplanStatus st = controller.replan(x, waiting, pending);
          const double ms = ms_since(t0);
          log.replans.push_back({t, ms, waiting.frame_id, int(st), controller.last_report()});
          have_waiting = false;
          if (st != io::ReplanStatus::kFailed) {
            busy = true;
            // The solver's compute time (or the fixed one, or the schedule's) is latency in sim time.
            ready_at = t + (opt.output_latency_s >= 0 ? opt.output_latency_s : std::max(ms * 1e-3, opt.output_schedule_s));
            pending.published_at = ready_at;
          }
        }
      }
      if (follower.evaluate(*use, t, q, v, setpoints)) drivers.send(t, setpoints);
    }
    drivers.step(uint64_t(std::llround(t * 1e6)), q.tail(nj), v.tail(nj), tau);
    const bool pushing = push_body >= 0 && t >= sc.push_time && t < sc.push_time + sc.push_duration;
    world.step(tau, pushing ? push_body : -1, sc.push_force);
    outcome.after_step(world, m);

    if (i % log_every == 0 && n_rows < log.rows.size()) {
      std::vector<double>& row = log.rows[n_rows++];
      robots::talos::center_of_mass(q.data(), com.data(), Jcom.data());
      robots::talos::center_of_mass(follower.q_ref().data(), com_ref.data(), Jcom.data());
      robots::talos::frame_placements(follower.q_ref().data(), placements_ref.data());
      robots::talos::frame_placements(q.data(), placements.data());
      const Eigen::Vector3d hand = world.body_pose(hand_link.body) * hand_link.X_body_link * hand_point;
      const Eigen::Isometry3d X_CW = (world.body_pose(cam_link.body) * cam_link.X_body_link).inverse();
      size_t c = 0;
      row[c++] = t;
      for (int k = 0; k < 3; ++k) row[c++] = q[k];
      for (int k = 0; k < 3; ++k) row[c++] = com[k];
      for (int k = 0; k < 3; ++k) row[c++] = com_ref[k];
      for (int k = 0; k < 3; ++k) row[c++] = hand[k];
      for (int k = 0; k < 3; ++k) row[c++] = placements_ref[12 * hand_frame_index + k];
      for (int k = 0; k < 3; ++k) row[c++] = outcome.hand_force()[k];
      row[c++] = outcome.foot_fz(0);
      row[c++] = outcome.foot_fz(1);
      row[c++] = t - use->state_stamp;
      for (const int f : sole_frame_index) {
        row[c++] = placements[12 * f];
        row[c++] = placements[12 * f + 2];
      }
      // The base's tilt, measured and the policy's: its y and x axes' world z components, roll
      // and pitch at small angles.
      for (const Eigen::VectorXd* qb : std::array<const Eigen::VectorXd*, 2>{&q, &follower.q_ref()}) {
        const Eigen::Quaterniond quat((*qb)[6], (*qb)[3], (*qb)[4], (*qb)[5]);
        const Eigen::Matrix3d R_base = quat.toRotationMatrix();
        row[c++] = R_base(2, 1);
        row[c++] = -R_base(2, 0);
      }
      // How the gripper turns on the table: its frame's z axis (up on the table) in the world, x
      // and y, and its heading (the frame's x axis about the world z), measured and the policy's.
      {
        const Eigen::Map<const Eigen::Matrix3d> R_hand(placements.data() + 12 * hand_frame_index + 3);
        const Eigen::Map<const Eigen::Matrix3d> R_hand_ref(placements_ref.data() + 12 * hand_frame_index + 3);
        row[c++] = R_hand(0, 2);
        row[c++] = R_hand(1, 2);
        row[c++] = std::atan2(R_hand(1, 0), R_hand(0, 0));
        row[c++] = std::atan2(R_hand_ref(1, 0), R_hand_ref(0, 0));
      }
      row[c++] = outcome.clearance();
      for (const int k : head_q) {
        row[c++] = q[k];
        row[c++] = follower.q_ref()[k];
      }
      for (int p = 0; p < n_points; ++p) {
        bool seen = false;
        row[c++] = point_error(sc.camera, X_CW, points[size_t(p)], sc.desired_px[size_t(p)], seen);
        row[c++] = seen ? 1.0 : 0.0;
      }
    }
    if (wall) std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(t + dt));
    if (m.fell && world.time() > m.fall_time + 0.5) break;  // no point simulating the robot on the floor
  }
  m.wall_time = std::chrono::duration<double>(Clock::now() - wall0).count();
  if (wall) {
    stop.store(true, std::memory_order_release);
    worker.join();
    log.replans = thread_replans;
  }
  log.rows.resize(n_rows);
  m.sim_time = world.time();
  m.sim_realtime_factor = m.sim_time / m.wall_time;

  // Outcome at the end of the run.
  world.get_state(q, v);
  const Eigen::Isometry3d X_CW = (world.body_pose(cam_link.body) * cam_link.X_body_link).inverse();
  for (int p = 0; p < n_points; ++p) {
    bool seen = false;
    m.visual_error_px_final = std::max(m.visual_error_px_final,
                                       point_error(sc.camera, X_CW, points[size_t(p)], sc.desired_px[size_t(p)], seen));
    m.points_seen_final += seen ? 1 : 0;
  }
  double se = 0.0;
  long ne = 0;
  const size_t err0 = log.columns.size() - size_t(2 * n_points);
  for (const auto& row : log.rows) {
    if (row[0] < m.sim_time - 1.0) continue;
    for (int p = 0; p < n_points; ++p) se += row[err0 + size_t(2 * p)] * row[err0 + size_t(2 * p)], ++ne;
  }
  m.visual_error_px_rms_last_1s = ne ? std::sqrt(se / double(ne)) : 0.0;
  const Eigen::Vector3d hand = world.body_pose(hand_link.body) * hand_link.X_body_link * hand_point;
  m.hand_position_error_m = (hand - sc.hand_target).norm();  // the shift moves the visual points only
  m.hand_force_final_n = outcome.final_hand_force();
  if (outcome.clearance_body() >= 0) m.table_clearance_body = world.robot().bodies[size_t(outcome.clearance_body())].name;
  add_replan_metrics(log, sc.target_shift, frame_period_ms, m);
  m.frames = camera.frames_captured();
  m.frames_dropped = camera.frames_dropped();
  m.task_success = !m.fell && m.visual_error_px_final < sc.success_visual_px &&
                   m.hand_position_error_m < sc.success_hand_m && m.hand_force_final_n > sc.success_hand_force_n;
  return m;
}

}  // namespace sim::talos
