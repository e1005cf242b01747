#include "sim/scenario.hpp"

#include <filesystem>

namespace sim {

std::string task_path(const std::string& name, const std::string& task_dir, const std::string& task_file) {
  return task_file.empty() ? (std::filesystem::path(task_dir) / (name + ".yaml")).string() : task_file;
}

Scenario scenario_from_task(const mpc::Task& task, const std::string& name) {
  Scenario s;
  s.name = name;
  s.task_file = task.file.string();
  s.duration = task.duration();
  s.posture = task.posture;
  s.camera_link = task.camera.frame;
  s.camera.width = task.camera.width;
  s.camera.height = task.camera.height;
  s.camera.fx = task.camera.fx;
  s.camera.fy = task.camera.fy;
  s.camera.cx = task.camera.cx;
  s.camera.cy = task.camera.cy;
  s.world.table.top_height = task.table.top_height;
  s.world.table.x = task.table.center.x();
  s.world.table.y = task.table.center.y();
  s.world.table.size_x = task.table.size.x();
  s.world.table.size_y = task.table.size.y();
  s.world.contact.mu = task.friction_mu;
  s.hand_contact = task.hand_contact_name;
  s.hand_target = task.hand_contact_W;
  s.points_W.assign(task.visual.points_W.begin(), task.visual.points_W.end());
  s.desired_px.assign(task.visual.desired_px.begin(), task.visual.desired_px.end());
  return s;
}

Scenario load_scenario(const std::string& name, const std::string& task_dir, const std::string& task_file) {
  return scenario_from_task(mpc::loadTask(task_path(name, task_dir, task_file)), name);
}

}  // namespace sim
