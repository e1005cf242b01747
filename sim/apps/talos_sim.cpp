// talos_sim: runs a closed-loop scenario of TALOS in the ODE simulator end to end and writes
// results/<scenario>/{metrics.json, signals.csv, replans.csv, *.png}.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "mpc/planned_controller.hpp"
#include "mpc/task.hpp"
#include "robots/talos/kernels.hpp"
#include "sim/closed_loop.hpp"
#include "sim/hold_controller.hpp"
#include "sim/scenario.hpp"
#include "sim/srdf.hpp"
#include "sim/talos_model.hpp"

namespace {

// --hold-joint JOINT=RAD entries into the hold controller's posture (q: 7 base coordinates, then
// the joints in the kernels' order).
void apply_hold_joints(const std::vector<std::string>& overrides, Eigen::VectorXd& posture) {
  const auto names = sim::talos::joint_names();
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    const auto it = std::find(names.begin(), names.end(), o.substr(0, eq));
    if (eq == std::string::npos || it == names.end())
      throw std::runtime_error(fmt::format("--hold-joint '{}': expected JOINT=RAD with a joint of the model", o));
    const std::string value = o.substr(eq + 1);
    const auto j = size_t(it - names.begin());
    double rad = 0;
    size_t used = 0;
    try {
      rad = std::stod(value, &used);
    } catch (const std::exception&) {
    }
    if (used == 0 || used != value.size())
      throw std::runtime_error(fmt::format("--hold-joint '{}': '{}' is not a number of radians", o, value));
    if (!(rad >= robots::talos::joint_lower[j] && rad <= robots::talos::joint_upper[j]))  // NaN too
      throw std::runtime_error(fmt::format("--hold-joint '{}': outside the joint's limits [{}, {}] rad", o,
                                           robots::talos::joint_lower[j], robots::talos::joint_upper[j]));
    posture[7 + Eigen::Index(j)] = rad;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"TALOS closed-loop simulation: ODE world, joint drivers, camera, controller; writes metrics.json, CSV logs and plots"};
  std::string scenario_name = "paper", task_file, out_dir, controller_name = "mpc", clock = "lockstep";
  std::string task_dir = SIM_TALOS_TASK_DIR;
  sim::talos::DataPaths paths;
  std::string bus_config = SIM_BUS_CONFIG;
  // The defaults are the structs' (camera, world, scenario, run), not copies of them.
  const sim::CameraConfig camera_defaults;
  const sim::Scenario scenario_defaults;
  double duration = -1, table_height = -1, pixel_noise = camera_defaults.pixel_noise_px,
         drop_rate = camera_defaults.drop_rate, camera_rate = camera_defaults.rate_hz, sim_dt = sim::WorldConfig{}.dt;
  double push_time = scenario_defaults.push_time, push_duration = scenario_defaults.push_duration;
  int latency_frames = camera_defaults.latency_frames;
  std::vector<double> target_shift{0, 0, 0}, push_force{0, 0, 0};
  uint64_t seed = camera_defaults.seed;
  bool no_plots = false, quick_step = false;
  std::vector<std::string> overrides;
  mpc::RecedingHorizonOptions mpc_opt;
  double deadline_ms = 0, output_latency_ms = -1, log_rate_hz = sim::talos::RunOptions{}.log_rate_hz;
  // Within the camera's 33 ms frame period and above the replans' p99 (17 to 30 ms on the 2-core
  // host): the solver's jitter does not reach the joints (docs/journal/sim.md, eighth session).
  double output_schedule_ms = 30;
  std::string scenarios;  // the task files of the default folder, for --help
  if (std::filesystem::is_directory(task_dir))
    for (const auto& e : std::filesystem::directory_iterator(task_dir))
      if (e.path().extension() == ".yaml" && e.path().filename().string()[0] != '.')  // not the tests' scratch files
        scenarios += (scenarios.empty() ? "" : ", ") + e.path().stem().string();
  app.add_option("--scenario", scenario_name,
                 fmt::format("scenario name: reads <task-dir>/<name>.yaml (in the default folder: {})", scenarios))
      ->capture_default_str();
  app.add_option("--task-dir", task_dir, "folder of the task files")->capture_default_str();
  app.add_option("--task", task_file, "task file (overrides --scenario's file)");
  app.add_option("--out", out_dir, "output folder (default results/<scenario>, or results/<task file's stem> with --task)");
  app.add_option("--controller", controller_name,
                 "mpc: the receding-horizon DDP of the task; hold: joint PD to the posture + gravity/contact compensation")
      ->check(CLI::IsMember({"mpc", "hold"}))->capture_default_str();
  app.add_option("--horizon", mpc_opt.horizon_s, "mpc: s of look-ahead")->check(CLI::Range(0.05, 5.0))->capture_default_str();
  app.add_option("--mpc-iterations", mpc_opt.max_iter, "mpc: DDP iterations per replan")->check(CLI::Range(1, 100))->capture_default_str();
  app.add_option("--deadline-ms", deadline_ms, "mpc: wall-clock budget of a replan's iterations (0: none)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--line-search-steps", mpc_opt.line_search_steps, "mpc: step lengths per line search (1, 1/2, ...)")
      ->check(CLI::Range(1, 30))
      ->capture_default_str();
  app.add_option("--feedback-gain", mpc_opt.feedback_gain, "mpc: multiplier of the policy's Riccati gains")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  app.add_option("--touch-window", mpc_opt.touch_window_s,
                 "mpc: s before the planned hand impact in which a measured touch-down moves the timeline (0: planned time only)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_flag("--latency-compensation", mpc_opt.latency_compensation,
               "mpc: plan from the measured state carried forward by the output delay (lockstep: --output-latency-ms or "
               "the --output-schedule-ms schedule; wallclock: the last replan's compute time)");
  app.add_option("--touch-tolerance", mpc_opt.touch_tolerance_m, "mpc: m above the table top that counts as a touch-down")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--reference-replan-shift", mpc_opt.reference_replan_shift_m,
                 "mpc: m the targets' estimate moves from the plan's before the plan's visual phase is re-solved for "
                 "it in the background (0: never)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--reference-replan-iterations", mpc_opt.reference_replan_iterations,
                 "mpc: DDP iterations of that background re-solve")->check(CLI::Range(1, 500))->capture_default_str();
  app.add_option("--reference-replan-coarsening", mpc_opt.reference_replan_coarsening,
                 "mpc: that re-solve on nodes this many dt apart, resampled onto the task's")
      ->check(CLI::Range(1, 10))->capture_default_str();
  int plan_coarsening = 1;
  app.add_option("--plan-coarsening", plan_coarsening,
                 "the offline reference plan on nodes this many dt apart first, then half as far apart while that "
                 "halves evenly, then on the task's (1: on the task's nodes alone; 4: about 2.4 times faster, "
                 "another closed loop)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  double reference_replan_delay_s = 1.0;
  CLI::Option* reference_replan_delay = app.add_option("--reference-replan-delay", reference_replan_delay_s,
                 "lockstep with --output-latency-ms: sim s after its request at which the re-solved plan is adopted "
                 "(the replan waits for it if need be; without --output-latency-ms it is adopted when it is ready)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--threads", mpc_opt.threads, "mpc: threads of the derivative pool")->check(CLI::Range(1, 8))->capture_default_str();
  CLI::Option* output_latency =
      app.add_option("--output-latency-ms", output_latency_ms,
                     "lockstep: fixed sim-time delay of every replan's output, a run then independent of the host's "
                     "load (instead of --output-schedule-ms); with --latency-compensation also its delay")
          ->check(CLI::NonNegativeNumber);
  reference_replan_delay->needs(output_latency);
  CLI::Option* schedule =
      app.add_option("--output-schedule-ms", output_schedule_ms,
                     "lockstep: every replan's output reaches the joints this long after its state, or when the "
                     "replan ends if later (a controller publishing on a fixed schedule; 0: when it ends); with "
                     "--latency-compensation also its delay")
          ->check(CLI::NonNegativeNumber)
          ->excludes("--output-latency-ms")
          ->capture_default_str();
  app.add_option("--clock", clock, "lockstep (the sim waits for the controller; its outputs reach the joints as --output-schedule-ms or "
                 "--output-latency-ms say) or wallclock (real time)")
      ->check(CLI::IsMember({"lockstep", "wallclock"}))->capture_default_str();
  app.add_option("--duration", duration, "s of sim time (default: the task's phases)")->check(CLI::PositiveNumber);
  app.add_option("--table-height", table_height, "m, top of the table (default: the task's)")->check(CLI::PositiveNumber);
  app.add_option("--target-shift", target_shift,
                 "m, world shift of the four visual target points (the controller plans with the task's points "
                 "and follows the camera)")
      ->expected(3)->capture_default_str();
  app.add_option("--pixel-noise", pixel_noise, "px, standard deviation of the feature noise")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--latency-frames", latency_frames, "camera latency in frames")->check(CLI::Range(0, 15))->capture_default_str();
  app.add_option("--drop-rate", drop_rate, "probability of a dropped frame")->check(CLI::Range(0.0, 0.99))->capture_default_str();
  app.add_option("--camera-rate", camera_rate, "Hz")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--push-force", push_force, "N, world force on the base during the push")->expected(3)->capture_default_str();
  app.add_option("--push-time", push_time, "s, start of the push")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--push-duration", push_duration, "s")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--log-rate", log_rate_hz, "Hz, rows of signals.csv (at most one per sim step)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--sim-dt", sim_dt, "s, ODE step (the drivers run at every step)")->check(CLI::Range(1e-5, 2e-3))->capture_default_str();
  app.add_flag("--quick-step", quick_step, "ODE's iterative dWorldQuickStep instead of the exact dWorldStep");
  const sim::ContactParams contact_defaults;
  double contact_stiffness = contact_defaults.stiffness, contact_damping = contact_defaults.damping,
         sole_damping = contact_defaults.sole_damping;
  app.add_option("--contact-stiffness", contact_stiffness, "N/m per contact point (floor, table, self)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--contact-damping", contact_damping, "N s/m per contact point of every body but the soles (the gripper on the table, self-contacts)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--sole-contact-damping", sole_damping, "N s/m per contact point of a sole")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  int self_neighbours = sim::WorldConfig{}.self_collision_neighbours;
  app.add_option("--self-collision-neighbours", self_neighbours,
                 "links at most this many hinges apart do not collide (0: the SRDF's disabled pairs only)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--seed", seed, "camera noise and drop seed")->capture_default_str();
  app.add_option("--urdf", paths.urdf, "robot URDF")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--srdf", paths.srdf, "robot SRDF (postures, disabled collision pairs)")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--collision-boxes", paths.collision_boxes, "per-link collision boxes")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--bus-config", bus_config, "firmware_bridge bus config (driver gains and limits)")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--hold-joint", overrides, "hold controller: JOINT=RAD replaces the posture's value (repeatable), "
                 "e.g. head_1_joint=0.6 to look down at the table");
  app.add_flag("--no-plots", no_plots, "skip the PNG plots");
  CLI11_PARSE(app, argc, argv);

  try {
    // One reading of the task file, validated: the scenario's world and camera, and the planner's task.
    const mpc::Task task_spec = mpc::loadTask(sim::task_path(scenario_name, task_dir, task_file));
    sim::Scenario sc = sim::scenario_from_task(task_spec, scenario_name);
    if (table_height > 0) sc.world.table.top_height = sc.hand_target.z() = table_height;
    sc.target_shift = Eigen::Vector3d(target_shift[0], target_shift[1], target_shift[2]);
    sc.camera.pixel_noise_px = pixel_noise;
    sc.camera.latency_frames = latency_frames;
    sc.camera.drop_rate = drop_rate;
    sc.camera.rate_hz = camera_rate;
    sc.camera.seed = seed;
    sc.push_force = Eigen::Vector3d(push_force[0], push_force[1], push_force[2]);
    sc.push_time = push_time;
    sc.push_duration = push_duration;
    sc.world.dt = sim_dt;
    sc.world.quick_step = quick_step;
    sc.world.contact.stiffness = contact_stiffness;
    sc.world.contact.damping = contact_damping;
    sc.world.contact.sole_damping = sole_damping;
    sc.world.self_collision_neighbours = self_neighbours;
    if (out_dir.empty())
      out_dir = "results/" + (task_file.empty() ? scenario_name : std::filesystem::path(task_file).stem().string());
    std::filesystem::create_directories(out_dir);

    if (clock == "wallclock" && output_latency_ms >= 0)
      throw std::runtime_error("--output-latency-ms applies to --clock lockstep only");
    if (clock == "wallclock" && schedule->count() > 0)
      throw std::runtime_error("--output-schedule-ms applies to --clock lockstep only");
    if (clock == "wallclock" || output_latency_ms >= 0) output_schedule_ms = -1;  // the default's, unused
    sim::talos::RunOptions opt;
    opt.clock = clock == "wallclock" ? sim::talos::ClockMode::kWallClock : sim::talos::ClockMode::kLockStep;
    opt.output_latency_s = output_latency_ms * 1e-3;
    opt.output_schedule_s = output_schedule_ms * 1e-3;
    opt.duration = duration;
    opt.log_rate_hz = log_rate_hz;
    opt.bus_config = bus_config;
    opt.urdf = paths.urdf;
    opt.srdf = paths.srdf;
    opt.collision_boxes = paths.collision_boxes;
    const sim::talos::RunInputs inputs = sim::talos::load_run_inputs(opt);  // before the plan: bad files fail now
    if (!overrides.empty() && controller_name != "hold")
      throw std::runtime_error("--hold-joint applies to --controller hold only");
    std::unique_ptr<runtime::io::Controller> controller;
    if (controller_name == "mpc") {
      // The controller plans on the task file with the world's table (the contact surface is an
      // input of the planner, as from a multi-contact planner); the targets' shift it only sees
      // through the camera.
      mpc::Task task = task_spec;
      task.table.top_height = sc.world.table.top_height;
      task.hand_contact_W.z() = sc.world.table.top_height;
      mpc_opt.deadline_s = deadline_ms * 1e-3;
      if (output_latency_ms >= 0) {
        mpc_opt.compensated_delay_s = output_latency_ms * 1e-3;
        mpc_opt.reference_replan_delay_s = reference_replan_delay_s;
      }
      if (output_schedule_ms > 0) mpc_opt.compensated_delay_s = output_schedule_ms * 1e-3;  // 0: the compute time
      mpc::PlannedController planned = mpc::makePlannedController(task, mpc_opt, plan_coarsening);
      fmt::print("offline plan: {} after {} iterations ({} on coarser nodes) in {:.2f} s\n",
                 runtime::toString(planned.plan->result.status), planned.plan->result.iterations,
                 mpc::coarseIterations(*planned.plan), planned.plan_wall_s);
      controller = std::move(planned.controller);
    } else {
      Eigen::VectorXd posture = sim::talos::srdf_posture(inputs.srdf, paths.srdf, sc.posture);
      apply_hold_joints(overrides, posture);
      controller = std::make_unique<sim::talos::HoldController>(posture, sim::talos::HoldController::Gains{});
    }

    sim::talos::RunLog log;
    const sim::talos::Metrics m = sim::talos::run_closed_loop(sc, *controller, opt, inputs, log);
    sim::talos::write_metrics_json(out_dir + "/metrics.json", sc, controller->name(), opt, m);
    sim::talos::write_log_csv(out_dir + "/signals.csv", out_dir + "/replans.csv", log);
    fmt::print("{}: {} s sim in {:.1f} s wall (x{:.2f}), fell={}{}, task_success={}, visual error final {:.1f} px, "
               "hand error {:.3f} m, foot slip {:.4f} m, replan p50 {:.2f} ms p99 {:.2f} ms, {} deadline misses\n",
               out_dir, m.sim_time, m.wall_time, m.sim_realtime_factor, m.fell,
               m.fell ? fmt::format(" ({} at {:.2f} s)", m.fall_reason, m.fall_time) : "", m.task_success,
               m.visual_error_px_final, m.hand_position_error_m, m.foot_slip_m, m.replan_ms_p50, m.replan_ms_p99,
               m.deadline_misses);
    if (!no_plots) {
      const std::string cmd = fmt::format("'{}' '{}' '{}'", PLOT_PYTHON, SIM_PLOT_SCRIPT, out_dir);
      if (std::system(cmd.c_str()) != 0) fmt::print(stderr, "warning: plotting failed ({}); CSV and metrics are written\n", cmd);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "talos_sim: {}\n", e.what());
    return 1;
  }
  return 0;
}
