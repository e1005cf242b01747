// talos_sim: runs a closed-loop scenario of TALOS in the ODE simulator end to end and writes
// results/<scenario>/{metrics.json, signals.csv, replans.csv, *.png}.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "mpc/planned_controller.hpp"
#include "mpc/task.hpp"
#include "robots/talos/kernels.hpp"
#include "sim/closed_loop.hpp"
#include "sim/hold_controller.hpp"
#include "sim/look_first.hpp"
#include "sim/stance_file.hpp"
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

// Every command-line value. The defaults are the structs' (camera, world, scenario, run), not
// copies of them; duration and table_height at -1: the task's.
struct Options {
  std::string scenario_name = "paper", task_dir = SIM_TALOS_TASK_DIR, task_file, out_dir;
  std::string controller_name = "mpc", clock = "lockstep";
  sim::talos::DataPaths paths;
  std::string bus_config = SIM_BUS_CONFIG;
  std::vector<std::string> overrides;  // --hold-joint
  // The scenario's variants.
  double duration = -1, table_height = -1;
  std::vector<double> target_shift{0, 0, 0}, push_force{0, 0, 0};
  double push_time = sim::Scenario{}.push_time, push_duration = sim::Scenario{}.push_duration;
  double pixel_noise = sim::CameraConfig{}.pixel_noise_px, drop_rate = sim::CameraConfig{}.drop_rate;
  double camera_rate = sim::CameraConfig{}.rate_hz;
  int latency_frames = sim::CameraConfig{}.latency_frames;
  uint64_t seed = sim::CameraConfig{}.seed;
  // The world.
  double sim_dt = sim::WorldConfig{}.dt;
  bool quick_step = false;
  double contact_stiffness = sim::ContactParams{}.stiffness, contact_damping = sim::ContactParams{}.damping;
  double sole_damping = sim::ContactParams{}.sole_damping;
  int self_neighbours = sim::WorldConfig{}.self_collision_neighbours;
  // The robot's own geometry (the boxes bound the meshes, and the pelvis's box pressed on the
  // left thigh's with up to 1.6 kN, turning the robot off its plan: docs/sim.md); the tests'
  // WorldConfig keeps the boxes.
  std::string self_collision = "meshes";
  // The controller.
  mpc::RecedingHorizonOptions mpc_opt;
  double deadline_ms = 0;
  int plan_coarsening = 1;
  double reference_replan_delay_s = 1.0;
  // The run.
  double output_latency_ms = -1;  // < 0: none fixed (the schedule's, or the replans' compute time)
  double log_rate_hz = sim::talos::RunOptions{}.log_rate_hz;
  // Within the camera's 33 ms frame period and above the replans' p99 (17 to 30 ms on the 2-core
  // host): the solver's jitter does not reach the joints (docs/journal/sim.md, eighth session).
  double output_schedule_ms = 30;
  bool schedule_given = false;  // --output-schedule-ms on the command line
  bool no_plots = false;
  // The stance: the look-first stance planner's, or the task file's.
  std::string stance = "look";
  sim::talos::LookOptions look;
  std::vector<double> hand_offsets;  // x y pairs; empty: look's grid
  std::string stance_from;  // a stance.json: an earlier look's stance, instead of this run's look
};

// The task files of a folder, for --help (not the tests' scratch files, which start with a dot).
std::string task_list(const std::string& task_dir) {
  std::string names;
  if (std::filesystem::is_directory(task_dir))
    for (const auto& e : std::filesystem::directory_iterator(task_dir))
      if (e.path().extension() == ".yaml" && e.path().filename().string()[0] != '.')
        names += (names.empty() ? "" : ", ") + e.path().stem().string();
  return names;
}

void add_options(CLI::App& app, Options& o) {
  app.add_option("--scenario", o.scenario_name,
                 fmt::format("scenario name: reads <task-dir>/<name>.yaml (in the default folder: {})", task_list(o.task_dir)))
      ->capture_default_str();
  app.add_option("--task-dir", o.task_dir, "folder of the task files")->capture_default_str();
  app.add_option("--task", o.task_file, "task file (overrides --scenario's file)");
  app.add_option("--out", o.out_dir, "output folder (default results/<scenario>, or results/<task file's stem> with --task)");
  app.add_option("--controller", o.controller_name,
                 "mpc: the receding-horizon DDP of the task; hold: joint PD to the posture + gravity/contact compensation")
      ->check(CLI::IsMember({"mpc", "hold"}))->capture_default_str();
  app.add_option("--horizon", o.mpc_opt.horizon_s, "mpc: s of look-ahead")->check(CLI::Range(0.05, 5.0))->capture_default_str();
  app.add_option("--mpc-iterations", o.mpc_opt.max_iter, "mpc: DDP iterations per replan")->check(CLI::Range(1, 100))->capture_default_str();
  app.add_option("--deadline-ms", o.deadline_ms, "mpc: wall-clock budget of a replan's iterations (0: none)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--line-search-steps", o.mpc_opt.line_search_steps, "mpc: step lengths per line search (1, 1/2, ...)")
      ->check(CLI::Range(1, 30))
      ->capture_default_str();
  app.add_option("--feedback-gain", o.mpc_opt.feedback_gain, "mpc: multiplier of the policy's Riccati gains")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  app.add_option("--touch-window", o.mpc_opt.touch_window_s,
                 "mpc: s before the planned hand impact in which a measured touch-down moves the timeline (0: planned time only)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_flag("--latency-compensation", o.mpc_opt.latency_compensation,
               "mpc: plan from the measured state carried forward by the output delay (lockstep: --output-latency-ms or "
               "the --output-schedule-ms schedule; wallclock: the last replan's compute time)");
  app.add_option("--touch-tolerance", o.mpc_opt.touch_tolerance_m, "mpc: m above the table top that counts as a touch-down")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--reference-replan-shift", o.mpc_opt.reference_replan_shift_m,
                 "mpc: m the targets' estimate moves from the plan's before the plan's visual phase is re-solved for "
                 "it in the background (0: never)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--reference-replan-iterations", o.mpc_opt.reference_replan_iterations,
                 "mpc: DDP iterations of that background re-solve")->check(CLI::Range(1, 500))->capture_default_str();
  app.add_option("--reference-replan-coarsening", o.mpc_opt.reference_replan_coarsening,
                 "mpc: that re-solve on nodes this many dt apart, resampled onto the task's")
      ->check(CLI::Range(1, 10))->capture_default_str();
  app.add_option("--plan-coarsening", o.plan_coarsening,
                 "the offline reference plan on nodes this many dt apart first, then half as far apart while that "
                 "halves evenly, then on the task's (1: on the task's nodes alone; 4: about 2.4 times faster, "
                 "another closed loop)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  CLI::Option* reference_replan_delay = app.add_option("--reference-replan-delay", o.reference_replan_delay_s,
                 "lockstep with --output-latency-ms: sim s after its request at which the re-solved plan is adopted "
                 "(the replan waits for it if need be; without --output-latency-ms it is adopted when it is ready)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--threads", o.mpc_opt.threads, "mpc: threads of the derivative pool")->check(CLI::Range(1, 8))->capture_default_str();
  CLI::Option* output_latency =
      app.add_option("--output-latency-ms", o.output_latency_ms,
                     "lockstep: fixed sim-time delay of every replan's output, a run then independent of the host's "
                     "load (instead of --output-schedule-ms); with --latency-compensation also its delay")
          ->check(CLI::NonNegativeNumber);
  reference_replan_delay->needs(output_latency);
  app.add_option("--output-schedule-ms", o.output_schedule_ms,
                 "lockstep: every replan's output reaches the joints this long after its state, or when the "
                 "replan ends if later (a controller publishing on a fixed schedule; 0: when it ends); with "
                 "--latency-compensation also its delay")
      ->check(CLI::NonNegativeNumber)
      ->excludes("--output-latency-ms")
      ->capture_default_str();
  app.add_option("--clock", o.clock, "lockstep (the sim waits for the controller; its outputs reach the joints as --output-schedule-ms or "
                 "--output-latency-ms say) or wallclock (real time)")
      ->check(CLI::IsMember({"lockstep", "wallclock"}))->capture_default_str();
  app.add_option("--duration", o.duration, "s of sim time (default: the task's phases)")->check(CLI::PositiveNumber);
  app.add_option("--table-height", o.table_height, "m, top of the table (default: the task's)")->check(CLI::PositiveNumber);
  app.add_option("--target-shift", o.target_shift,
                 "m, world shift of the four visual target points (--stance look measures them before the plan; "
                 "with --stance task the controller plans with the task's points and follows the camera)")
      ->expected(3)->capture_default_str();
  app.add_option("--pixel-noise", o.pixel_noise, "px, standard deviation of the feature noise")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--latency-frames", o.latency_frames, "camera latency in frames")->check(CLI::Range(0, 15))->capture_default_str();
  app.add_option("--drop-rate", o.drop_rate, "probability of a dropped frame")->check(CLI::Range(0.0, 0.99))->capture_default_str();
  app.add_option("--camera-rate", o.camera_rate, "Hz")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--push-force", o.push_force, "N, world force on the base during the push")->expected(3)->capture_default_str();
  app.add_option("--push-time", o.push_time, "s, start of the push")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--push-duration", o.push_duration, "s")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--log-rate", o.log_rate_hz, "Hz, rows of signals.csv (at most one per sim step)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--sim-dt", o.sim_dt, "s, ODE step (the drivers run at every step)")->check(CLI::Range(1e-5, 2e-3))->capture_default_str();
  app.add_flag("--quick-step", o.quick_step, "ODE's iterative dWorldQuickStep instead of the exact dWorldStep");
  app.add_option("--contact-stiffness", o.contact_stiffness, "N/m per contact point (floor, table, self)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--contact-damping", o.contact_damping, "N s/m per contact point of every body but the soles (the gripper on the table, self-contacts)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--sole-contact-damping", o.sole_damping, "N s/m per contact point of a sole")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--self-collision-neighbours", o.self_neighbours,
                 "links at most this many hinges apart do not collide (0: the SRDF's disabled pairs only)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--self-collision", o.self_collision,
                 "robot-robot contacts on the URDF's collision meshes (ODE trimesh) or on their boxes; the boxes "
                 "meet the floor and the table either way")
      ->check(CLI::IsMember({"meshes", "boxes"}))->capture_default_str();
  app.add_option("--seed", o.seed, "camera noise and drop seed")->capture_default_str();
  app.add_option("--urdf", o.paths.urdf, "robot URDF")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--srdf", o.paths.srdf, "robot SRDF (postures, disabled collision pairs)")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--collision-boxes", o.paths.collision_boxes, "per-link collision boxes")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--bus-config", o.bus_config, "firmware_bridge bus config (driver gains and limits)")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--hold-joint", o.overrides, "hold controller: JOINT=RAD replaces the posture's value (repeatable), "
                 "e.g. head_1_joint=0.6 to look down at the table");
  app.add_flag("--no-plots", o.no_plots, "skip the PNG plots");
  app.add_option("--stance", o.stance,
                 "mpc: look: before the motion, stand with the head down for --look-duration s and measure the "
                 "targets, then plan the task for them with the hand point of least whole-plan cost among "
                 "--hand-offsets (on the task's nodes; writes stance.json; the motion's run then starts standing); "
                 "task: the task file's targets and hand point, a shift of the targets learned through the camera "
                 "on the way")
      ->check(CLI::IsMember({"look", "task"}))->capture_default_str();
  app.add_option("--look-duration", o.look.duration_s, "s of the look (frames from half of it on are fitted)")
      ->check(CLI::Range(0.2, 10.0))->capture_default_str();
  app.add_option("--look-head-pitch", o.look.head_pitch_rad, "rad, head_1_joint during the look (down positive)")
      ->capture_default_str();
  app.add_option("--hand-offsets", o.hand_offsets,
                 "m, DX DY pairs from the task's hand point tried by the look's stance (default: forward 0, 0.06, "
                 "0.12 times right 0, 0.04, 0.08)")
      ->expected(2, 64);
  app.add_option("--stance-from", o.stance_from,
                 "mpc, --stance look: the stance an earlier look chose (its stance.json: the measured targets and "
                 "the hand point) instead of a look and its plans; the plan is solved for it as the look solved it, "
                 "so the run repeats that look's run")
      ->check(CLI::ExistingFile);
}

// The options that apply to one controller or stance only, given with another.
void check_option_combinations(const CLI::App& app, const Options& o) {
  if (!o.overrides.empty() && o.controller_name != "hold")
    throw std::runtime_error("--hold-joint applies to --controller hold only");
  if (!o.stance_from.empty() && (o.controller_name != "mpc" || o.stance != "look"))
    throw std::runtime_error("--stance-from applies to --controller mpc with --stance look");
  if (o.controller_name != "mpc") return;  // hold has no stance
  if (o.stance == "look" && app.count("--plan-coarsening"))
    throw std::runtime_error("--plan-coarsening applies to --stance task (the look's plans are on the task's nodes)");
  if (o.stance == "look" && o.stance_from.empty()) return;
  for (const char* name : {"--look-duration", "--look-head-pitch", "--hand-offsets"})
    if (app.count(name))
      throw std::runtime_error(o.stance == "task" ? fmt::format("{} applies to --stance look", name)
                                                  : fmt::format("{} applies to a look, which --stance-from replaces", name));
}

// The task's scenario with the command line's variants.
sim::Scenario make_scenario(const Options& o, const mpc::Task& task) {
  sim::Scenario sc = sim::scenario_from_task(task, o.scenario_name);
  if (o.table_height > 0) sc.world.table.top_height = sc.hand_target.z() = o.table_height;
  sc.target_shift = Eigen::Vector3d(o.target_shift[0], o.target_shift[1], o.target_shift[2]);
  sc.camera.pixel_noise_px = o.pixel_noise;
  sc.camera.latency_frames = o.latency_frames;
  sc.camera.drop_rate = o.drop_rate;
  sc.camera.rate_hz = o.camera_rate;
  sc.camera.seed = o.seed;
  sc.push_force = Eigen::Vector3d(o.push_force[0], o.push_force[1], o.push_force[2]);
  sc.push_time = o.push_time;
  sc.push_duration = o.push_duration;
  sc.world.dt = o.sim_dt;
  sc.world.quick_step = o.quick_step;
  sc.world.contact.stiffness = o.contact_stiffness;
  sc.world.contact.damping = o.contact_damping;
  sc.world.contact.sole_damping = o.sole_damping;
  sc.world.self_collision_neighbours = o.self_neighbours;
  sc.world.self_collision_meshes = o.self_collision == "meshes";
  return sc;
}

// The output schedule in force: none (-1) in wall-clock mode or with a fixed output latency.
double schedule_in_force_ms(const Options& o) {
  return o.clock == "wallclock" || o.output_latency_ms >= 0 ? -1.0 : o.output_schedule_ms;
}

sim::talos::RunOptions make_run_options(const Options& o) {
  if (o.clock == "wallclock" && o.output_latency_ms >= 0)
    throw std::runtime_error("--output-latency-ms applies to --clock lockstep only");
  if (o.clock == "wallclock" && o.schedule_given)
    throw std::runtime_error("--output-schedule-ms applies to --clock lockstep only");
  sim::talos::RunOptions opt;
  opt.clock = o.clock == "wallclock" ? sim::talos::ClockMode::kWallClock : sim::talos::ClockMode::kLockStep;
  opt.output_latency_s = o.output_latency_ms * 1e-3;
  opt.output_schedule_s = schedule_in_force_ms(o) * 1e-3;
  opt.duration = o.duration;
  opt.log_rate_hz = o.log_rate_hz;
  return opt;
}

// The planner's task on the world's table (the contact surface is an input of the planner, as
// from a multi-contact planner).
mpc::Task planning_task(const mpc::Task& task_spec, const sim::Scenario& sc) {
  mpc::Task task = task_spec;
  task.table.top_height = sc.world.table.top_height;
  task.hand_contact_W.z() = sc.world.table.top_height;
  return task;
}

mpc::RecedingHorizonOptions mpc_options(const Options& o) {
  mpc::RecedingHorizonOptions mpc_opt = o.mpc_opt;
  mpc_opt.deadline_s = o.deadline_ms * 1e-3;
  if (o.output_latency_ms >= 0) {
    mpc_opt.compensated_delay_s = o.output_latency_ms * 1e-3;
    mpc_opt.reference_replan_delay_s = o.reference_replan_delay_s;
  }
  const double schedule_ms = schedule_in_force_ms(o);
  if (schedule_ms > 0) mpc_opt.compensated_delay_s = schedule_ms * 1e-3;  // 0: the compute time
  return mpc_opt;
}

// The controller of task's plan, solved now (printed).
std::unique_ptr<runtime::io::Controller> planned_controller(const mpc::Task& task, const Options& o, int plan_coarsening) {
  mpc::PlannedController planned = mpc::makePlannedController(task, mpc_options(o), plan_coarsening);
  fmt::print("offline plan: {} after {} iterations ({} on coarser nodes) in {:.2f} s\n",
             runtime::toString(planned.plan->result.status), planned.plan->result.iterations,
             mpc::coarseIterations(*planned.plan), planned.plan_wall_s);
  return std::move(planned.controller);
}

// mpc: the receding-horizon controller of the task; the targets' shift it only sees through the
// camera. hold: joint PD to the scenario's posture, with --hold-joint's values.
std::unique_ptr<runtime::io::Controller> make_controller(const Options& o, const mpc::Task& task_spec,
                                                         const sim::Scenario& sc, const sim::talos::RunInputs& inputs) {
  if (o.controller_name == "hold") {
    Eigen::VectorXd posture = sim::talos::srdf_posture(inputs.srdf, sc.posture);
    apply_hold_joints(o.overrides, posture);
    return std::make_unique<sim::talos::HoldController>(posture, sim::talos::HoldController::Gains{});
  }
  return planned_controller(planning_task(task_spec, sc), o, o.plan_coarsening);
}

// --stance look: the look, the stance's choice (printed, and written to stance.json), and the
// controller of the chosen plan. sc learns the hand point and the measured shift.
std::unique_ptr<runtime::io::Controller> look_first_controller(const Options& o, const mpc::Task& task_spec,
                                                               sim::Scenario& sc, const sim::talos::RunInputs& inputs,
                                                               const std::string& out_dir) {
  sim::talos::LookOptions look = o.look;
  if (!o.hand_offsets.empty()) look.hand_offsets = mpc::handOffsetsFromPairs(o.hand_offsets, "--hand-offsets");
  const mpc::RecedingHorizonOptions mpc_opt = mpc_options(o);
  mpc::PlanOptions po;
  po.threads = mpc_opt.threads;
  po.box = mpc_opt.box;
  sim::talos::LookFirst lf =
      sim::talos::look_and_choose_stance(sc, planning_task(task_spec, sc), inputs, make_run_options(o), look, po);
  fmt::print("look: {} frames fitted, targets measured at ({:.4f}, {:.4f}, {:.4f}) m from the task's\n", lf.fits,
             lf.target_shift.x(), lf.target_shift.y(), lf.target_shift.z());
  fmt::print("{}", mpc::describeHandPointChoice(lf.choice));
  fmt::print("stance: {} plans in {:.1f} s\n", lf.choice.candidates.size(), lf.choice_wall_s);
  sim::talos::write_stance_json(out_dir + "/stance.json", sc, lf);
  sc.hand_target = lf.choice.task.hand_contact_W;
  sc.planned_target_shift = lf.target_shift;
  return std::move(mpc::makePlannedController(lf.choice.task, mpc_opt, std::move(lf.choice.plan)).controller);
}

// --stance-from: an earlier look's stance, and the controller of its plan (solved as the look
// solved the chosen point's). sc learns the hand point and the measured shift.
std::unique_ptr<runtime::io::Controller> stance_file_controller(const Options& o, const mpc::Task& task_spec,
                                                                sim::Scenario& sc) {
  const sim::talos::Stance stance = sim::talos::read_stance_json(o.stance_from);
  const mpc::Task task = sim::talos::task_with_stance(planning_task(task_spec, sc), stance, o.stance_from);
  fmt::print("stance from {}: targets at ({:.4f}, {:.4f}, {:.4f}) m from the task's, hand point ({:.3f}, {:.3f}) m\n",
             o.stance_from, stance.target_shift.x(), stance.target_shift.y(), stance.target_shift.z(),
             stance.hand_point.x(), stance.hand_point.y());
  sc.hand_target = task.hand_contact_W;
  sc.planned_target_shift = stance.target_shift;
  return planned_controller(task, o, 1);
}

void print_summary(const std::string& out_dir, const sim::talos::Metrics& m) {
  fmt::print("{}: {} s sim in {:.1f} s wall (x{:.2f}), fell={}{}, task_success={}, visual error final {:.1f} px, "
             "hand error {:.3f} m, foot slip {:.4f} m, replan p50 {:.2f} ms p99 {:.2f} ms, {} deadline misses\n",
             out_dir, m.sim_time, m.wall_time, m.sim_realtime_factor, m.fell,
             m.fell ? fmt::format(" ({} at {:.2f} s)", m.fall_reason, m.fall_time) : "", m.task_success,
             m.visual_error_px_final, m.hand_position_error_m, m.foot_slip_m, m.replan_ms_p50, m.replan_ms_p99,
             m.deadline_misses);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"TALOS closed-loop simulation: ODE world, joint drivers, camera, controller; writes metrics.json, CSV logs and plots"};
  Options o;
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  o.schedule_given = app.count("--output-schedule-ms") > 0;

  try {
    // One reading of the task file, validated: the scenario's world and camera, and the planner's task.
    check_option_combinations(app, o);
    const mpc::Task task_spec = mpc::loadTask(sim::task_path(o.scenario_name, o.task_dir, o.task_file));
    sim::Scenario sc = make_scenario(o, task_spec);
    const std::string out_dir =
        !o.out_dir.empty() ? o.out_dir
                           : "results/" + (o.task_file.empty() ? o.scenario_name : std::filesystem::path(o.task_file).stem().string());
    std::filesystem::create_directories(out_dir);
    const sim::talos::RunOptions opt = make_run_options(o);
    const sim::talos::RunInputs inputs = sim::talos::load_run_inputs(o.paths, o.bus_config);  // before the plan: bad files fail now
    if (sc.world.self_collision_meshes) sim::load_collision_meshes(inputs.robot);  // so do the meshes' files
    const bool stance_planned = o.controller_name == "mpc" && o.stance == "look";
    const std::unique_ptr<runtime::io::Controller> controller =
        !stance_planned         ? make_controller(o, task_spec, sc, inputs)
        : o.stance_from.empty() ? look_first_controller(o, task_spec, sc, inputs, out_dir)
                                : stance_file_controller(o, task_spec, sc);

    sim::talos::RunLog log;
    const sim::talos::Metrics m = sim::talos::run_closed_loop(sc, *controller, opt, inputs, log);
    sim::talos::write_metrics_json(out_dir + "/metrics.json", sc, controller->name(), opt, m);
    sim::talos::write_log_csv(out_dir + "/signals.csv", out_dir + "/replans.csv", log);
    print_summary(out_dir, m);
    if (!o.no_plots) {
      const std::string cmd = fmt::format("'{}' '{}' '{}'", PLOT_PYTHON, SIM_PLOT_SCRIPT, out_dir);
      if (std::system(cmd.c_str()) != 0) fmt::print(stderr, "warning: plotting failed ({}); CSV and metrics are written\n", cmd);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "talos_sim: {}\n", e.what());
    return 1;
  }
  return 0;
}
