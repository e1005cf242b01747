#include "sim/scenario.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <stdexcept>

namespace sim {
namespace {

struct Reader {
  std::string file;
  YAML::Node get(const YAML::Node& n, const std::string& key, const std::string& path) const {
    const YAML::Node c = n[key];
    if (!c) throw std::runtime_error(fmt::format("{}: missing field '{}{}'", file, path, key));
    return c;
  }
  double num(const YAML::Node& n, const std::string& key, const std::string& path) const {
    try {
      return get(n, key, path).as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(fmt::format("{}: field '{}{}' must be a number", file, path, key));
    }
  }
  std::vector<double> vec(const YAML::Node& n, const std::string& key, const std::string& path, size_t size) const {
    const YAML::Node c = get(n, key, path);
    if (!c.IsSequence() || c.size() != size)
      throw std::runtime_error(fmt::format("{}: field '{}{}' must be a list of {} numbers", file, path, key, size));
    std::vector<double> out;
    for (const auto& x : c) out.push_back(x.as<double>());
    return out;
  }
};

}  // namespace

Scenario load_scenario(const std::string& name, const std::string& task_dir, const std::string& task_file) {
  Scenario s;
  s.name = name;
  s.task_file = task_file.empty() ? fmt::format("{}/{}.yaml", task_dir, name) : task_file;
  const Reader r{s.task_file};
  YAML::Node root;
  try {
    root = YAML::LoadFile(s.task_file);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(fmt::format("{}: cannot open task file (scenario '{}')", s.task_file, name));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", s.task_file, e.what()));
  }
  try {
    if (root["robot"] && root["robot"]["posture"]) s.posture = root["robot"]["posture"].as<std::string>();
    if (const YAML::Node cam = root["camera"]) {
      if (cam["frame"]) s.camera_link = cam["frame"].as<std::string>();
      s.camera.width = int(r.num(cam, "width", "camera."));
      s.camera.height = int(r.num(cam, "height", "camera."));
      s.camera.fx = r.num(cam, "fx", "camera.");
      s.camera.fy = r.num(cam, "fy", "camera.");
      s.camera.cx = r.num(cam, "cx", "camera.");
      s.camera.cy = r.num(cam, "cy", "camera.");
    }
    const YAML::Node table = r.get(root, "table", "");
    s.world.table.top_height = r.num(table, "top_height", "table.");
    const auto c = r.vec(table, "center", "table.", 2), sz = r.vec(table, "size", "table.", 2);
    s.world.table.x = c[0];
    s.world.table.y = c[1];
    s.world.table.size_x = sz[0];
    s.world.table.size_y = sz[1];
    const YAML::Node hand = r.get(root, "hand_contact", "");
    const auto hp = r.vec(hand, "point", "hand_contact.", 3);
    if (hand["contact"]) s.hand_contact = hand["contact"].as<std::string>();
    s.hand_target = Eigen::Vector3d(hp[0], hp[1], hp[2]);
    const YAML::Node vt = r.get(root, "visual_targets", "");
    const YAML::Node pts = r.get(vt, "points", "visual_targets."), des = r.get(vt, "desired_px", "visual_targets.");
    if (!pts.IsSequence() || !des.IsSequence() || pts.size() != des.size() || pts.size() == 0)
      throw std::runtime_error(fmt::format("{}: visual_targets.points and .desired_px must be lists of equal, non-zero length", s.task_file));
    for (size_t i = 0; i < pts.size(); ++i) {
      const std::string at = fmt::format("visual_targets.points[{}]", i);
      if (pts[i].size() != 3 || des[i].size() != 2)
        throw std::runtime_error(fmt::format("{}: {} must be [x, y, z] and desired_px[{}] [u, v]", s.task_file, at, i));
      s.points_W.emplace_back(pts[i][0].as<double>(), pts[i][1].as<double>(), pts[i][2].as<double>());
      s.desired_px.emplace_back(des[i][0].as<double>(), des[i][1].as<double>());
    }
    if (root["contacts"] && root["contacts"]["friction_mu"]) s.world.contact.mu = root["contacts"]["friction_mu"].as<double>();
    if (const YAML::Node phases = root["phases"]) {
      double d = 0.0;
      for (size_t i = 0; i < phases.size(); ++i) d += r.num(phases[i], "duration", fmt::format("phases[{}].", i));
      s.duration = d;
    }
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", s.task_file, e.what()));
  }
  return s;
}

}  // namespace sim
