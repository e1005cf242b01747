// metrics.json and the CSV logs of a closed-loop run.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "output_format.hpp"
#include "sim/closed_loop.hpp"

namespace sim::talos {
void write_metrics_json(const std::string& path, const Scenario& sc, const std::string& controller,
                        const RunOptions& opt, const Metrics& m) {
  std::ofstream out = open_output(path);
  const auto b = [](bool x) { return x ? "true" : "false"; };
  out << "{\n";
  out << "  \"scenario\": " << json_string(sc.name) << ",\n";
  out << "  \"task_file\": " << json_string(sc.task_file) << ",\n";
  out << "  \"controller\": " << json_string(controller) << ",\n";
  out << "  \"clock\": " << json_string(opt.clock == ClockMode::kLockStep ? "lock-step" : "wall-clock") << ",\n";
  // null: each replan's measured compute time delays its output.
  out << "  \"output_latency_ms\": "
      << (opt.clock == ClockMode::kLockStep && opt.output_latency_s >= 0 ? json_number(1e3 * opt.output_latency_s) : "null")
      << ",\n";
  out << "  \"output_schedule_ms\": "
      << (opt.clock == ClockMode::kLockStep && opt.output_latency_s < 0 && opt.output_schedule_s >= 0
              ? json_number(1e3 * opt.output_schedule_s)
              : "null")
      << ",\n";
  out << "  \"fell\": " << b(m.fell) << ",\n";
  out << "  \"fall_reason\": " << json_string(m.fall_reason) << ",\n";
  out << "  \"fall_time_s\": " << json_number(m.fall_time) << ",\n";
  out << "  \"task_success\": " << b(m.task_success) << ",\n";
  out << "  \"visual_error_px_final\": " << json_number(m.visual_error_px_final) << ",\n";
  out << "  \"visual_error_px_rms_last_1s\": " << json_number(m.visual_error_px_rms_last_1s) << ",\n";
  out << "  \"points_seen_final\": " << m.points_seen_final << ",\n";
  out << "  \"n_points\": " << m.n_points << ",\n";
  out << "  \"hand_position_error_m\": " << json_number(m.hand_position_error_m) << ",\n";
  out << "  \"hand_target_m\": " << json_array(sc.hand_target) << ",\n";
  out << "  \"hand_force_peak_n\": " << json_number(m.hand_force_peak_n) << ",\n";
  out << "  \"hand_force_peak_10ms_n\": " << json_number(m.hand_force_peak_10ms_n) << ",\n";
  out << "  \"hand_force_peak_time_s\": " << json_number(m.hand_force_peak_time) << ",\n";
  out << "  \"hand_touchdown_time_s\": " << json_number(m.hand_touchdown_time) << ",\n";
  out << "  \"hand_force_final_n\": " << json_number(m.hand_force_final_n) << ",\n";
  out << "  \"foot_slip_m\": " << json_number(m.foot_slip_m) << ",\n";
  out << "  \"base_height_min_m\": " << json_number(m.base_height_min) << ",\n";
  out << "  \"table_clearance_min_m\": " << json_number(m.table_clearance_min_m) << ",\n";
  out << "  \"table_clearance_body\": " << json_string(m.table_clearance_body) << ",\n";
  out << "  \"table_clearance_time_s\": " << json_number(m.table_clearance_time) << ",\n";
  out << "  \"self_contact_steps\": " << m.self_contact_steps << ",\n";
  out << "  \"self_contacts\": [";
  for (size_t i = 0; i < m.self_contacts.size(); ++i) {
    const Metrics::SelfContact& c = m.self_contacts[i];
    out << (i ? ",\n" : "\n") << "    {\"bodies\": \"" << c.a << '/' << c.b << "\", \"steps\": " << c.steps
        << ", \"first_time_s\": " << json_number(c.first_time) << ", \"peak_force_n\": " << json_number(c.peak_force_n) << '}';
  }
  out << (m.self_contacts.empty() ? "],\n" : "\n  ],\n");
  out << "  \"self_pairs_disabled_at_rest\": [";
  for (size_t i = 0; i < m.self_pairs_disabled_at_rest.size(); ++i)
    out << (i ? ", " : "") << '"' << m.self_pairs_disabled_at_rest[i] << '"';
  out << "],\n";
  out << "  \"replans\": " << m.replans << ",\n";
  out << "  \"failed_replans\": " << m.failed_replans << ",\n";
  out << "  \"replans_without_step\": " << m.replans_without_step << ",\n";
  out << "  \"target_estimate_error_m\": " << json_number(m.target_estimate_error_m) << ",\n";
  out << "  \"reference_updates\": " << m.reference_updates << ",\n";
  out << "  \"reference_solve_s\": " << json_number(m.reference_solve_s) << ",\n";
  out << "  \"initial_plan_ms\": " << json_number(m.initial_plan_ms) << ",\n";
  out << "  \"replan_ms_p50\": " << json_number(m.replan_ms_p50) << ",\n";
  out << "  \"replan_ms_p99\": " << json_number(m.replan_ms_p99) << ",\n";
  out << "  \"replan_ms_max\": " << json_number(m.replan_ms_max) << ",\n";
  out << "  \"deadline_ms\": " << json_number(1000.0 / sc.camera.rate_hz) << ",\n";
  out << "  \"deadline_misses\": " << m.deadline_misses << ",\n";
  out << "  \"frames\": " << m.frames << ",\n";
  out << "  \"frames_dropped\": " << m.frames_dropped << ",\n";
  out << "  \"sim_time_s\": " << json_number(m.sim_time) << ",\n";
  out << "  \"wall_time_s\": " << json_number(m.wall_time) << ",\n";
  out << "  \"sim_realtime_factor\": " << json_number(m.sim_realtime_factor) << ",\n";
  out << "  \"settings\": {\"sim_dt_s\": " << json_number(sc.world.dt) << ", \"control_rate_hz\": " << json_number(sc.control_rate_hz)
      << ", \"camera_rate_hz\": " << json_number(sc.camera.rate_hz) << ", \"pixel_noise_px\": " << json_number(sc.camera.pixel_noise_px)
      << ", \"latency_frames\": " << sc.camera.latency_frames << ", \"drop_rate\": " << json_number(sc.camera.drop_rate)
      << ", \"table_top_height_m\": " << json_number(sc.world.table.top_height)
      << ", \"target_shift_m\": [" << json_number(sc.target_shift.x()) << ", " << json_number(sc.target_shift.y()) << ", "
      << json_number(sc.target_shift.z()) << "], \"push_force_n\": [" << json_number(sc.push_force.x()) << ", " << json_number(sc.push_force.y())
      << ", " << json_number(sc.push_force.z()) << "], \"push_time_s\": " << json_number(sc.push_time)
      << ", \"friction_mu\": " << json_number(sc.world.contact.mu) << ", \"contact_stiffness_n_per_m\": "
      << json_number(sc.world.contact.stiffness) << ", \"contact_damping_ns_per_m\": " << json_number(sc.world.contact.damping)
      << ", \"sole_contact_damping_ns_per_m\": " << json_number(sc.world.contact.sole_damping) << "}\n";
  out << "}\n";
}

void write_log_csv(const std::string& signals_path, const std::string& replans_path, const RunLog& log) {
  std::ofstream s = open_output(signals_path);
  for (size_t c = 0; c < log.columns.size(); ++c) s << (c ? "," : "") << log.columns[c];
  s << "\n";
  for (const auto& row : log.rows) {
    for (size_t c = 0; c < row.size(); ++c) s << (c ? "," : "") << fmt::format("{:.6g}", row[c]);
    s << "\n";
  }
  std::ofstream r = open_output(replans_path);
  r << "t,compute_ms,frame_id,status,iterations,step,line_search_trials,cost,gap,target_dx,target_dy,target_dz\n";
  for (const auto& p : log.replans) {
    const auto& d = p.report.target_shift;
    r << fmt::format("{:.6g},{:.6g},{},{},{},{:.6g},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", p.t, p.compute_ms,
                     p.frame_id, p.status, p.report.iterations, p.report.step, p.report.line_search_trials,
                     p.report.cost, p.report.gap, d[0], d[1], d[2]);
  }
}

}  // namespace sim::talos
