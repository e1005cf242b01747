#include "sim/stance_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <stdexcept>

#include "output_format.hpp"

namespace sim::talos {

void write_stance_json(const std::string& path, const Scenario& sc, const LookFirst& lf) {
  std::ofstream out = open_output(path);
  // The shift and the hand point with every digit: read_stance_json reads them back.
  out << "{\n";
  out << "  \"look_fits\": " << lf.fits << ",\n";
  out << "  \"target_shift_measured_m\": " << json_array(lf.target_shift, true) << ",\n";
  out << "  \"target_shift_world_m\": " << json_array(sc.target_shift) << ",\n";
  out << "  \"target_shift_error_m\": " << json_number((lf.target_shift - sc.target_shift).norm()) << ",\n";
  out << "  \"hand_point_m\": " << json_array(lf.choice.task.hand_contact_W, true) << ",\n";
  out << "  \"choice_wall_s\": " << json_number(lf.choice_wall_s) << ",\n";
  out << "  \"best\": " << lf.choice.best << ",\n";
  out << "  \"candidates\": [\n";
  for (size_t i = 0; i < lf.choice.candidates.size(); ++i) {
    const auto& c = lf.choice.candidates[i];
    out << "    {\"offset_m\": " << json_array(c.offset) << ", \"cost\": " << json_number(c.cost)
        << ", \"converged\": " << (c.converged ? "true" : "false")
        << ", \"visual_error_px\": " << json_number(c.visual_error_px) << "}"
        << (i + 1 < lf.choice.candidates.size() ? "," : "") << "\n";
  }
  out << "  ]\n}\n";
}

Stance read_stance_json(const std::string& path) {
  YAML::Node root;  // JSON is YAML's flow style
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
  const auto vec3 = [&](const char* key) {
    const YAML::Node n = root[key];
    const std::string expected = fmt::format("{}: {}: expected 3 finite numbers", path, key);
    if (!n || !n.IsSequence() || n.size() != 3) throw std::runtime_error(expected);
    Eigen::Vector3d v;
    try {
      for (int i = 0; i < 3; ++i) v[i] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(expected);
    }
    if (!v.allFinite()) throw std::runtime_error(expected);
    return v;
  };
  return {vec3("target_shift_measured_m"), vec3("hand_point_m")};
}

mpc::Task task_with_stance(const mpc::Task& planning_task, const Stance& stance, const std::string& path) {
  if (stance.hand_point.z() != planning_task.table.top_height)
    throw std::runtime_error(fmt::format("{}: hand_point_m is at z = {} m, the table top at {} m: a stance for another table",
                                         path, stance.hand_point.z(), planning_task.table.top_height));
  if (!planning_task.table.covers(stance.hand_point.head<2>()))
    throw std::runtime_error(fmt::format("{}: hand_point_m ({}, {}) m is off the table", path, stance.hand_point.x(),
                                         stance.hand_point.y()));
  mpc::Task task = mpc::withTargetsShifted(planning_task, stance.target_shift);
  task.hand_contact_W = stance.hand_point;
  return task;
}

}  // namespace sim::talos
