// One closed-loop run of a scenario: the ODE world at its step, the joint drivers at every sim
// step, the camera at its frame rate, the controller replanning at every delivered frame from
// the measured state and features, and the 1 kHz loop between replans evaluating the policy
// into driver setpoints.
//
// Clock modes:
//   lock-step   deterministic given the compute times: replan() runs with the world paused, its
//               measured wall time delays its policy in sim time (a slow solver is latency), and
//               frames that arrive while it is busy wait (only the newest is kept).
//   wall-clock  real time: the sim thread sleeps to keep sim time = wall time and the controller
//               runs on its own thread, handed state and features and returning policies through
//               LatestBox (no locks on the 1 kHz path).
#pragma once
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "firmware_bridge/bus_config.hpp"
#include "runtime/io/controller.hpp"
#include "sim/collision_boxes.hpp"
#include "sim/robot_description.hpp"
#include "sim/scenario.hpp"
#include "sim/srdf.hpp"
#include "sim/talos_model.hpp"

namespace sim::talos {

enum class ClockMode { kLockStep, kWallClock };

struct RunOptions {
  ClockMode clock = ClockMode::kLockStep;
  // Lock-step: a replan's output reaches the loop this long after its state in sim time; < 0:
  // the replan's measured compute time. Fixed, a run no longer depends on the host's load.
  double output_latency_s = -1.0;
  // Lock-step, with output_latency_s < 0: a replan's output reaches the loop this long after its
  // state, or when the replan ends if that is later (a controller publishing on a fixed schedule:
  // the solver's jitter no longer reaches the robot, its overruns still do). < 0: when it ends.
  double output_schedule_s = -1.0;
  double duration = -1.0;        // s; < 0: the scenario's
  double log_rate_hz = 100.0;
};

// Logged signals at log_rate_hz (one row per sample) and one row per replan.
struct RunLog {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  struct Replan {
    double t = 0, compute_ms = 0;
    uint64_t frame_id = 0;
    int status = 0;
    runtime::io::ReplanReport report;
  };
  std::vector<Replan> replans;
};

struct Metrics {
  bool fell = false;
  std::string fall_reason;
  double fall_time = -1.0;
  bool task_success = false;
  double visual_error_px_final = 0, visual_error_px_rms_last_1s = 0;
  double hand_position_error_m = 0, hand_force_peak_n = 0, hand_force_final_n = 0;
  double hand_force_peak_10ms_n = 0;  // peak of the force's 10 ms mean (a 100 Hz wrist sensor's view)
  double hand_force_peak_time = -1.0, hand_touchdown_time = -1.0;  // s; -1: the hand never touched the table
  double foot_slip_m = 0;
  double replan_ms_p50 = 0, replan_ms_p99 = 0, replan_ms_max = 0, initial_plan_ms = 0;
  int replans = 0, deadline_misses = 0, failed_replans = 0;
  int replans_without_step = 0;  // replans whose line search accepted no step (the policy is the warm start's)
  double target_estimate_error_m = 0;  // |the last replan's target_shift - the world's unplanned one|
  int reference_updates = 0;           // plans re-solved for moved targets (the last replan's report)
  double reference_solve_s = 0;        // wall time of the last one
  uint64_t frames = 0, frames_dropped = 0;
  double sim_time = 0, wall_time = 0, sim_realtime_factor = 0;
  int points_seen_final = 0, n_points = 0;
  double base_height_min = 0;
  // The least table clearance of the bodies that must not touch it (World::table_clearance) until
  // a fall, where and when: how near a run came to a thigh or the pelvis on the table's corner.
  double table_clearance_min_m = std::numeric_limits<double>::infinity();
  std::string table_clearance_body;
  double table_clearance_time = -1.0;
  long self_contact_steps = 0;  // sim steps with at least one robot-robot contact
  // Each pair of robot bodies that touched: the plans know no self-contact, so these are forces
  // the controller does not model.
  struct SelfContact {
    std::string a, b;         // body names
    long steps = 0;           // sim steps in contact
    double first_time = -1.0;  // s
    double peak_force_n = 0;  // the largest |net force| between the two in one step
  };
  std::vector<SelfContact> self_contacts;  // most steps first
  std::vector<std::string> self_pairs_disabled_at_rest;  // "a/b": link boxes touching at the start posture
};

// The files a run reads (the robot's URDF, SRDF and collision boxes, the bus config of its joint
// drivers), loaded: talos_sim loads them before the offline plan, so that a bad file fails at
// once. Throws naming the file.
struct RunInputs {
  RobotDescription robot;
  CollisionBoxes boxes;
  Srdf srdf;
  fb::BridgeConfig bus;
};
RunInputs load_run_inputs(const DataPaths& paths, const std::string& bus_config);

// Throws std::runtime_error on bad inputs (sizes, names).
Metrics run_closed_loop(const Scenario& sc, runtime::io::Controller& controller, const RunOptions& opt,
                        const RunInputs& inputs, RunLog& log);

void write_metrics_json(const std::string& path, const Scenario& sc, const std::string& controller,
                        const RunOptions& opt, const Metrics& m);
void write_log_csv(const std::string& signals_path, const std::string& replans_path, const RunLog& log);

}  // namespace sim::talos
