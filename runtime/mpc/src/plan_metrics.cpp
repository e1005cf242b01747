#include "mpc/plan_metrics.hpp"

#include <fmt/format.h>
#include <fmt/os.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "runtime/multibody/multibody_action.hpp"

namespace mpc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

fmt::ostream openOut(const std::filesystem::path& file) {
  try {
    return fmt::output_file(file.string());
  } catch (const std::system_error& e) {
    throw std::runtime_error(fmt::format("{}: cannot write: {}", file.string(), e.what()));
  }
}

std::string num(double x) { return std::isfinite(x) ? fmt::format("{:.9g}", x) : "null"; }

}  // namespace

std::array<Eigen::Vector2d, 4> projectTargets(const Task& task, const TaskModels& m, const Eigen::VectorXd& q) {
  Eigen::VectorXd P(12 * m.robot->nFrames());
  m.robot->frame_placements(q.data(), P.data());
  const Eigen::Vector3d p_WC = P.segment<3>(12 * m.camera_frame);
  const Eigen::Map<const Eigen::Matrix3d> R_WC(P.data() + 12 * m.camera_frame + 3);
  std::array<Eigen::Vector2d, 4> s;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p_C = R_WC.transpose() * (task.visual.points_W[i] - p_WC);
    if (p_C.z() <= 0) {
      s[i] = Eigen::Vector2d::Constant(kNaN);
      continue;
    }
    s[i] = Eigen::Vector2d(task.camera.cx + task.camera.fx * p_C.x() / p_C.z(),
                           task.camera.cy + task.camera.fy * p_C.y() / p_C.z());
  }
  return s;
}

PlanMetrics evaluatePlan(const Task& task, const TaskModels& m, const Plan& plan) {
  const auto& robot = *m.robot;
  const int nq = robot.nq, nv = robot.nv, nu = robot.nu, nb = robot.nb();
  const int N = m.timeline.size();
  PlanMetrics r;
  r.converged = plan.result.status == runtime::SolverStatus::Converged;
  r.iterations = plan.result.iterations;
  r.solve_time_s = plan.result.t_total;
  r.cost_final = plan.result.cost;
  r.gap_final = plan.result.gap;
  r.stop_final = plan.result.stop;

  Eigen::VectorXd P(12 * robot.nFrames()), tau(nv), a(nv), lambda(32);
  Eigen::MatrixXd Jcom(3, nv);
  double sq = 0;
  int n_com = 0;
  for (int k = 0; k < N; ++k) {
    const NodeRef& ref = m.timeline.node(k);
    const Eigen::VectorXd& x = plan.xs[k];
    const Eigen::VectorXd q = x.head(nq), v = x.tail(nv);
    if (ref.impulse) continue;
    NodeSignals s;
    s.t = ref.t;
    s.node = k;
    robot.center_of_mass(q.data(), s.com.data(), Jcom.data());
    s.com_ref = ref.com;
    const double e = (s.com - s.com_ref).norm();
    sq += e * e;
    ++n_com;
    r.com_tracking_error_max_m = std::max(r.com_tracking_error_max_m, e);
    const auto feat = projectTargets(task, m, q);
    for (int i = 0; i < 4; ++i) s.visual_err_px[i] = (feat[i] - task.visual.desired_px[i]).norm();
    robot.frame_placements(q.data(), P.data());
    s.hand = P.segment<3>(12 * m.hand_frame);

    // Contact forces from the node's own dynamics (its contact set, gains and references).
    const auto& model = dynamic_cast<const runtime::ContactActionModel&>(*m.running[k]);
    const runtime::ContactSetBinding* set = model.contactSet();
    tau.head(nb).setZero();
    tau.tail(nu) = plan.us[k];
    set->dynamics(q.data(), v.data(), tau.data(), model.gains().data(), model.contactReference().data(), a.data(),
                  lambda.data());
    int row = 0;
    for (const auto& c : set->contacts) {
      if (c.name == "left_foot") s.f_left = lambda.segment<6>(row);
      else if (c.name == "right_foot") s.f_right = lambda.segment<6>(row);
      else if (c.frame == m.hand_frame) {
        s.f_hand = lambda.segment<3>(row);
        s.hand_in_contact = true;
      }
      row += c.dim;
    }
    if (s.hand_in_contact) r.hand_force_peak_n = std::max(r.hand_force_peak_n, s.f_hand.norm());
    r.max_torque_ratio = std::max(
        r.max_torque_ratio, (plan.us[k].array().abs() / robot.effort_limit.array()).maxCoeff());
    r.signals.push_back(s);
  }
  r.com_tracking_error_rms_m = n_com ? std::sqrt(sq / n_com) : 0.0;
  if (!r.signals.empty()) r.hand_force_final_n = r.signals.back().f_hand.norm();

  for (const auto& x : plan.xs) {
    const Eigen::VectorXd qj = x.segment(robot.nqBase(), nu);
    const double over = (qj - robot.joint_upper).maxCoeff(), under = (robot.joint_lower - qj).maxCoeff();
    r.max_joint_limit_violation = std::max({r.max_joint_limit_violation, over, under});
  }
  const Eigen::VectorXd qf = plan.xs.back().head(nq);
  const auto feat = projectTargets(task, m, qf);
  for (int i = 0; i < 4; ++i) {
    r.visual_error_px_final[i] = (feat[i] - task.visual.desired_px[i]).norm();
    r.visual_error_px_final_max = std::max(r.visual_error_px_final_max, r.visual_error_px_final[i]);
    if (!std::isfinite(r.visual_error_px_final[i])) r.visual_error_px_final_max = kNaN;
  }
  robot.frame_placements(qf.data(), P.data());
  r.hand_position_error_m = (P.segment<3>(12 * m.hand_frame) - task.hand_contact_W).norm();
  // Each sole against its start moved by its own steps: a foot that never swings should not move.
  const auto landingError = [&](const std::string& foot, const Eigen::Vector3d& start, int frame) {
    Eigen::Vector3d landing = start;
    for (const auto& ph : task.phases)
      if (ph.swing.set && ph.swing.contact == foot) landing += ph.swing.step;
    return (P.segment<3>(12 * frame) - landing).norm();
  };
  r.foot_landing_error_m = std::max(landingError("left_foot", m.start.left_foot.p, m.left_foot_frame),
                                    landingError("right_foot", m.start.right_foot.p, m.right_foot_frame));
  return r;
}

void writeMetricsJson(const std::filesystem::path& file, const Task& task, const PlanMetrics& r, const Plan& plan) {
  auto out = openOut(file);
  const auto& c = task.camera;
  out.print("{{\n");
  out.print("  \"task\": \"{}\",\n", task.file.string());
  out.print("  \"status\": \"{}\",\n", runtime::toString(plan.result.status));
  out.print("  \"converged\": {},\n", r.converged ? "true" : "false");
  out.print("  \"iterations\": {},\n", r.iterations);
  out.print("  \"iterations_fddp_stage\": {},\n", plan.stage1_iterations);
  out.print("  \"iterations_on_coarse_nodes\": {},\n", coarseIterations(plan));
  out.print("  \"coarse_levels\": [");
  for (std::size_t i = 0; i < plan.coarse_levels.size(); ++i) {
    const CoarseLevel& l = plan.coarse_levels[i];
    out.print("{}{{\"dt_s\": {}, \"iterations\": {}, \"solve_time_s\": {}}}", i ? ", " : "", num(l.dt), l.iterations,
              num(l.solve_time_s));
  }
  out.print("],\n");
  out.print("  \"solve_time_s\": {},\n", num(r.solve_time_s));
  out.print("  \"cost_final\": {},\n", num(r.cost_final));
  out.print("  \"gap_final\": {},\n", num(r.gap_final));
  out.print("  \"stop_final\": {},\n", num(r.stop_final));
  out.print("  \"nodes\": {},\n", plan.us.size());
  out.print("  \"duration_s\": {},\n", num(task.duration()));
  out.print("  \"camera_intrinsics\": {{\"width\": {}, \"height\": {}, \"fx\": {}, \"fy\": {}, \"cx\": {}, \"cy\": {}, "
            "\"frame\": \"{}\"}},\n",
            c.width, c.height, num(c.fx), num(c.fy), num(c.cx), num(c.cy), c.frame);
  out.print("  \"target_points_m\": [");
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& p = task.visual.points_W[i];
    out.print("{}[{}, {}, {}]", i ? ", " : "", num(p.x()), num(p.y()), num(p.z()));
  }
  out.print("],\n");
  out.print("  \"visual_error_px_final\": {{\"per_point\": [{}, {}, {}, {}], \"max\": {}}},\n",
            num(r.visual_error_px_final[0]), num(r.visual_error_px_final[1]), num(r.visual_error_px_final[2]),
            num(r.visual_error_px_final[3]), num(r.visual_error_px_final_max));
  out.print("  \"hand_position_error_m\": {},\n", num(r.hand_position_error_m));
  out.print("  \"foot_landing_error_m\": {},\n", num(r.foot_landing_error_m));
  out.print("  \"com_tracking_error_rms_m\": {},\n", num(r.com_tracking_error_rms_m));
  out.print("  \"com_tracking_error_max_m\": {},\n", num(r.com_tracking_error_max_m));
  out.print("  \"max_joint_limit_violation\": {},\n", num(r.max_joint_limit_violation));
  out.print("  \"max_torque_ratio\": {},\n", num(r.max_torque_ratio));
  out.print("  \"hand_force_peak_n\": {},\n", num(r.hand_force_peak_n));
  out.print("  \"hand_force_final_n\": {},\n", num(r.hand_force_final_n));
  out.print("  \"iteration_log\": [");
  for (std::size_t i = 0; i < plan.stats.size(); ++i) {
    const auto& s = plan.stats[i];
    out.print("{}\n    {{\"cost\": {}, \"gap\": {}, \"stop\": {}, \"alpha\": {}, \"reg\": {}, \"t_calc_diff_s\": {}, "
              "\"t_backward_s\": {}, \"t_forward_s\": {}, \"line_search_trials\": {}}}",
              i ? "," : "", num(s.cost), num(s.gap), num(s.stop), num(s.alpha), num(s.reg), num(s.t_calc_diff),
              num(s.t_backward), num(s.t_forward), s.line_search_trials);
  }
  out.print("\n  ]\n}}\n");
}

void writeTrajectoryCsv(const std::filesystem::path& file, const TaskModels& m, const PlanMetrics& r,
                        const Plan& plan) {
  const auto& robot = *m.robot;
  auto out = openOut(file);
  out.print("t");
  for (int i = 0; i < robot.nq; ++i) out.print(",q{}", i);
  for (int i = 0; i < robot.nv; ++i) out.print(",v{}", i);
  for (int i = 0; i < robot.nu; ++i) out.print(",tau_{}", robot.joint_names[i]);
  for (const char* c : {"left_foot", "right_foot"})
    for (const char* a : {"x", "y", "z", "tx", "ty", "tz"}) out.print(",f_{}_{}", c, a);
  for (const char* a : {"x", "y", "z"}) out.print(",f_right_hand_{}", a);
  out.print("\n");
  for (const NodeSignals& s : r.signals) {
    const Eigen::VectorXd& x = plan.xs[s.node];
    out.print("{:.4f}", s.t);
    for (int i = 0; i < x.size(); ++i) out.print(",{:.9g}", x[i]);
    for (int i = 0; i < robot.nu; ++i) out.print(",{:.9g}", plan.us[s.node][i]);
    for (int i = 0; i < 6; ++i) out.print(",{:.9g}", s.f_left[i]);
    for (int i = 0; i < 6; ++i) out.print(",{:.9g}", s.f_right[i]);
    for (int i = 0; i < 3; ++i) out.print(",{:.9g}", s.f_hand[i]);
    out.print("\n");
  }
}

void writeSignalsCsv(const std::filesystem::path& file, const PlanMetrics& r) {
  auto out = openOut(file);
  out.print("t,com_x,com_y,com_z,com_ref_x,com_ref_y,com_ref_z,visual_err_px_0,visual_err_px_1,visual_err_px_2,"
            "visual_err_px_3,hand_x,hand_y,hand_z\n");
  for (const NodeSignals& s : r.signals) {
    out.print("{:.4f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", s.t, s.com.x(), s.com.y(), s.com.z(), s.com_ref.x(),
              s.com_ref.y(), s.com_ref.z());
    for (double e : s.visual_err_px) out.print(",{}", std::isfinite(e) ? fmt::format("{:.6g}", e) : "nan");
    out.print(",{:.9g},{:.9g},{:.9g}\n", s.hand.x(), s.hand.y(), s.hand.z());
  }
}

}  // namespace mpc
